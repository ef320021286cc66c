// The libcurl Chat Completions client against a real HTTP test server.
#include "scadas/backends/openai/llm_client.hpp"

#include <gtest/gtest.h>

#include <atomic>
#include <fstream>
#include <sstream>

#include "scadas/core/adas_functions.hpp"
#include "scadas/core/realdata.hpp"
#include "scadas/model_server/chat_test_server.hpp"

namespace scadas {
namespace {

using testing::CannedReply;
using testing::ChatTestServer;
using testing::ErrorReply;
using testing::ReceivedRequest;
using testing::TextReply;
using testing::ToolCallReply;

std::string RealData(const std::string& rel) {
  std::optional<std::filesystem::path> dir = RealDataDir();
  if (!dir) return "";
  std::ifstream in(*dir / "openai" / rel);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

LlmConfig OpenAi(const ChatTestServer& s) {
  LlmConfig c;
  c.base_url = s.base_url();
  c.api_key = "sk-test";
  c.model = "gpt-4o";
  c.timeout_ms = 5000;
  c.sleep = [](double) {};
  return c;
}

ChatRequest Hello() {
  ChatRequest r;
  r.module = "refiner";
  r.messages = {{{"role", "user"}, {"content", "Hello!"}}};
  return r;
}

TEST(LlmClient, OpenAiRequestCarriesUrlHeadersModelAndLimits) {
  ChatTestServer server([](const ReceivedRequest&) { return TextReply("hi"); });
  auto client = MakeHttpLlmClient(OpenAi(server));
  ChatRequest req = Hello();
  req.tools = AdasToolSchemas();
  req.tool_choice = "auto";
  auto r = client->Complete(req);
  ASSERT_TRUE(r.ok()) << r.status().ToString();
  EXPECT_EQ(r->content, "hi");
  EXPECT_EQ(r->usage.prompt_tokens, 100);
  ASSERT_EQ(server.requests().size(), 1u);
  const ReceivedRequest got = server.requests()[0];
  EXPECT_EQ(got.method, "POST");
  EXPECT_EQ(got.target, "/v1/chat/completions");
  EXPECT_EQ(got.headers.at("authorization"), "Bearer sk-test");
  EXPECT_EQ(got.headers.count("api-key"), 0u);
  auto body = got.Json();
  EXPECT_EQ(body["model"], "gpt-4o");
  EXPECT_EQ(body["max_tokens"], 300);
  EXPECT_EQ(body["temperature"], 0);
  EXPECT_TRUE(body.contains("seed"));
  EXPECT_EQ(body["tools"], AdasToolSchemas());
  EXPECT_EQ(body["tool_choice"], "auto");
}

TEST(LlmClient, AzureRequestUsesDeploymentUrlApiVersionAndApiKeyHeader) {
  ChatTestServer server([](const ReceivedRequest&) { return TextReply("hi"); });
  LlmConfig c;
  c.kind = LlmConfig::Kind::kAzure;
  c.azure_endpoint = server.root_url();
  c.azure_deployment = "gpt4o-prod";
  c.api_key = "azure-key";
  c.sleep = [](double) {};
  ASSERT_TRUE(MakeHttpLlmClient(c)->Complete(Hello()).ok());
  const ReceivedRequest got = server.requests().at(0);
  EXPECT_EQ(got.target, "/openai/deployments/gpt4o-prod/chat/completions?api-version=2024-10-21");
  EXPECT_EQ(got.headers.at("api-key"), "azure-key");
  EXPECT_EQ(got.headers.count("authorization"), 0u);
  EXPECT_FALSE(got.Json().contains("model"));
}

TEST(LlmClient, ParsesToolCallsWithStringArguments) {
  ChatTestServer server([](const ReceivedRequest&) {
    return ToolCallReply("set_speed", {{"speed", 40}});
  });
  auto r = MakeHttpLlmClient(OpenAi(server))->Complete(Hello());
  ASSERT_TRUE(r.ok());
  ASSERT_EQ(r->tool_calls.size(), 1u);
  EXPECT_EQ(r->tool_calls[0], (FunctionCall{"set_speed", {{"speed", 40}}}));
  EXPECT_EQ(r->finish_reason, "tool_calls");
}

TEST(LlmClient, ErrorBodiesAreQuotedAndNotRetried) {
  std::atomic<int> calls{0};
  ChatTestServer server([&](const ReceivedRequest&) {
    ++calls;
    return ErrorReply(401, "Incorrect API key provided: sk-test.");
  });
  auto r = MakeHttpLlmClient(OpenAi(server))->Complete(Hello());
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.status().message().find("HTTP 401"), std::string::npos);
  EXPECT_NE(r.status().message().find("Incorrect API key provided"), std::string::npos);
  EXPECT_EQ(calls, 1);
}

TEST(LlmClient, RealErrorBodiesFromTheApiAreQuoted) {
  std::string body = RealData("errors/400_context_length_exceeded.json");
  if (body.empty()) GTEST_SKIP() << kNoRealData;
  ChatTestServer server(
      [&](const ReceivedRequest&) { return CannedReply{400, body, {}, 0, false, {}}; });
  auto r = MakeHttpLlmClient(OpenAi(server))->Complete(Hello());
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.status().message().find("context length"), std::string::npos) << r.status().message();
}

TEST(LlmClient, RetriesA429HonouringRetryAfter) {
  std::atomic<int> calls{0};
  std::string quota = RealData("errors/429_insufficient_quota.json");
  ChatTestServer server([&](const ReceivedRequest&) {
    if (++calls == 1) {
      CannedReply r = ErrorReply(429, "Rate limit reached", "tokens");
      r.headers = {{"Retry-After", "2"}};
      return r;
    }
    return TextReply("ok");
  });
  std::vector<double> waits;
  LlmConfig c = OpenAi(server);
  c.sleep = [&](double s) { waits.push_back(s); };
  auto r = MakeHttpLlmClient(c)->Complete(Hello());
  ASSERT_TRUE(r.ok()) << r.status().ToString();
  EXPECT_EQ(r->attempts, 2);
  ASSERT_EQ(waits.size(), 1u);
  EXPECT_DOUBLE_EQ(waits[0], 2.0);
}

TEST(LlmClient, RetriesServerErrorsWithBackoffThenGivesUpClearly) {
  std::atomic<int> calls{0};
  ChatTestServer server([&](const ReceivedRequest&) {
    ++calls;
    return ErrorReply(503, "The server is overloaded", "server_error");
  });
  std::vector<double> waits;
  LlmConfig c = OpenAi(server);
  c.max_retries = 2;
  c.sleep = [&](double s) { waits.push_back(s); };
  auto r = MakeHttpLlmClient(c)->Complete(Hello());
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.status().code(), Status::Code::kUnavailable);
  EXPECT_NE(r.status().message().find("overloaded"), std::string::npos);
  EXPECT_EQ(calls, 3);
  ASSERT_EQ(waits.size(), 2u);
  EXPECT_LT(waits[0], waits[1]);  // exponential
}

TEST(LlmClient, TimeoutIsUnavailableAndNamesTheWait) {
  ChatTestServer server([](const ReceivedRequest&) {
    CannedReply r = TextReply("late");
    r.delay_s = 1.5;
    return r;
  });
  LlmConfig c = OpenAi(server);
  c.timeout_ms = 300;
  c.max_retries = 1;
  auto r = MakeHttpLlmClient(c)->Complete(Hello());
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.status().code(), Status::Code::kUnavailable);
  EXPECT_NE(r.status().message().find("timed out"), std::string::npos) << r.status().message();
}

TEST(LlmClient, GarbageTruncatedAndHungUpRepliesAreErrorsNotCrashes) {
  const std::vector<CannedReply> replies = {
      {200, "<html>Bad gateway</html>", {}, 0, false, {}},
      {200, R"({"choices":[{"message":{"content":"hel)", {}, 0, false, {}},
      {200, R"({"choices":[]})", {}, 0, false, {}},
      {200,
       R"({"choices":[{"message":{"tool_calls":[{"function":{"name":"set_speed","arguments":"{"}}]}}]})",
       {},
       0,
       false},
      {200,
       R"({"choices":[{"message":{"content":"x"}}],"usage":{"prompt_tokens":null}})",
       {},
       0,
       false},
      // Found by fuzz_function_call: a count past int was converted to int.
      {200,
       R"({"choices":[{"message":{"content":"x"}}],"usage":{"prompt_tokens":1.11111e+84}})",
       {},
       0,
       false},
      {200,
       R"({"choices":[{"message":{"content":"x"}}],"usage":{"completion_tokens":-5}})",
       {},
       0,
       false},
      {200, "", {}, 0, true},
  };
  for (const CannedReply& reply : replies) {
    ChatTestServer server([&](const ReceivedRequest&) { return reply; });
    LlmConfig c = OpenAi(server);
    c.max_retries = 1;
    auto r = MakeHttpLlmClient(c)->Complete(Hello());
    EXPECT_FALSE(r.ok()) << reply.body;
  }
}

TEST(LlmClient, FallsBackToPlainJsonWhenStructuredOutputIsRefused) {
  ChatTestServer server([](const ReceivedRequest& req) {
    auto body = req.Json();
    if (body["response_format"].value("type", "") == "json_schema") {
      return ErrorReply(400,
                        "Invalid parameter: 'response_format' of type 'json_schema' is not "
                        "supported with this model.");
    }
    return TextReply(R"({"intent":"unknown"})");
  });
  ChatRequest req = Hello();
  req.response_format = {{"type", "json_schema"},
                         {"json_schema", {{"name", "x"}, {"schema", {{"type", "object"}}}}}};
  auto r = MakeHttpLlmClient(OpenAi(server))->Complete(req);
  ASSERT_TRUE(r.ok()) << r.status().ToString();
  ASSERT_EQ(server.requests().size(), 2u);
  EXPECT_EQ(server.requests()[1].Json()["response_format"]["type"], "json_object");
}

TEST(LlmClient, ParsesTheReferenceResponsesOfTheOpenApiSpec) {
  std::string text = RealData("chat_default.response.json");
  if (text.empty()) GTEST_SKIP() << kNoRealData;
  auto plain = ParseChatResponse(text);
  ASSERT_TRUE(plain.ok());
  EXPECT_FALSE(plain->content.empty());
  EXPECT_EQ(plain->usage.prompt_tokens, 19);
  auto tools = ParseChatResponse(RealData("chat_functions_tool_calls.response.json"));
  ASSERT_TRUE(tools.ok());
  ASSERT_EQ(tools->tool_calls.size(), 1u);
  EXPECT_EQ(tools->tool_calls[0].arguments["location"], "Boston, MA");
}

TEST(LlmConfig, EnvironmentSelectsOpenAiOrAzure) {
  setenv("OPENAI_BASE_URL", "http://127.0.0.1:8081/v1/", 1);
  unsetenv("OPENAI_API_KEY");
  unsetenv("AZURE_OPENAI_ENDPOINT");
  auto local = LlmConfigFromEnv();
  ASSERT_TRUE(local.ok()) << "a local server needs no key";
  EXPECT_EQ(ChatCompletionsUrl(*local), "http://127.0.0.1:8081/v1/chat/completions");
  // --model / --base-url (or the config file) win over the environment.
  setenv("SCADAS_MODEL", "from-env", 1);
  auto given = LlmConfigFromEnv({"llama-3.1-8b", "http://127.0.0.1:9090/v1"});
  ASSERT_TRUE(given.ok()) << given.status().message();
  EXPECT_EQ(given->model, "llama-3.1-8b");
  EXPECT_EQ(ChatCompletionsUrl(*given), "http://127.0.0.1:9090/v1/chat/completions");
  auto from_env = LlmConfigFromEnv();
  ASSERT_TRUE(from_env.ok());
  EXPECT_EQ(from_env->model, "from-env");
  unsetenv("SCADAS_MODEL");
  unsetenv("OPENAI_BASE_URL");
  EXPECT_FALSE(LlmConfigFromEnv().ok()) << "the public API needs a key";
  EXPECT_TRUE(LlmConfigFromEnv({"", "http://127.0.0.1:9090/v1"}).ok())
      << "a --base-url to a local server needs no key either";
  setenv("AZURE_OPENAI_ENDPOINT", "https://x.openai.azure.com/", 1);
  setenv("AZURE_OPENAI_API_KEY", "k", 1);
  EXPECT_FALSE(LlmConfigFromEnv().ok()) << "no deployment";
  setenv("AZURE_OPENAI_DEPLOYMENT", "dep", 1);
  auto azure = LlmConfigFromEnv();
  ASSERT_TRUE(azure.ok());
  EXPECT_EQ(
      ChatCompletionsUrl(*azure),
      "https://x.openai.azure.com/openai/deployments/dep/chat/completions?api-version=2024-10-21");
  unsetenv("AZURE_OPENAI_ENDPOINT");
  unsetenv("AZURE_OPENAI_API_KEY");
  unsetenv("AZURE_OPENAI_DEPLOYMENT");
}

}  // namespace
}  // namespace scadas
