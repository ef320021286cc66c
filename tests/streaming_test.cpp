// Streaming: server-sent events read as they come (real OpenAI streams from
// $SCADAS_REALDATA), the reply passed on sentence by sentence only once
// the guard has cleared it, a server that refuses streaming asked without,
// and a streamed session recorded and replayed offline byte for byte.
#include "scadas/backends/openai/streaming.hpp"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <mutex>
#include <nlohmann/json.hpp>
#include <sstream>

#include "scadas/agent/agent.hpp"
#include "scadas/backends/local/local_modules.hpp"
#include "scadas/backends/openai/llm_backend.hpp"
#include "scadas/core/realdata.hpp"
#include "scadas/model_server/chat_test_server.hpp"
#include "scadas/model_server/scripted_chat_model.hpp"
#include "scadas/model_server/server_variants.hpp"
#include "scadas/sim/virtual_vehicle.hpp"
#include "test_fixtures.hpp"

namespace scadas {
namespace {

namespace fs = std::filesystem;
using testing::CannedReply;
using testing::ChatTestServer;
using testing::ReceivedRequest;

TEST(Sse, RealOpenAiStreamsFoldIntoTheirReplies) {
  std::optional<fs::path> real = RealDataDir();
  if (!real) GTEST_SKIP() << kNoRealData;
  fs::path dir = *real / "openai" / "sse_recorded_openai_python";
  if (!fs::is_directory(dir)) GTEST_SKIP() << "no " << dir.string();
  int files = 0, with_calls = 0, with_text = 0;
  for (const auto& e : fs::directory_iterator(dir)) {
    std::ifstream in(e.path());
    std::stringstream ss;
    ss << in.rdbuf();
    std::string bytes = ss.str();
    // Fed in small, uneven pieces, as a socket delivers them.
    std::string streamed;
    SseChatReader reader([&streamed](std::string_view piece) { streamed += piece; });
    for (size_t i = 0; i < bytes.size(); i += 37)
      reader.Feed(std::string_view(bytes).substr(i, 37));
    Result<ChatResponse> r = reader.Finish();
    ASSERT_TRUE(r.ok()) << e.path() << ": " << r.status().ToString();
    EXPECT_TRUE(reader.saw_done()) << e.path();
    EXPECT_EQ(streamed, r->content) << e.path();
    ++files;
    with_calls += !r->tool_calls.empty();
    with_text += !r->content.empty();
    for (const FunctionCall& c : r->tool_calls) {
      EXPECT_FALSE(c.name.empty()) << e.path();
      EXPECT_TRUE(c.arguments.is_object()) << e.path();
    }
  }
  EXPECT_GE(files, 10);
  EXPECT_GE(with_calls, 3);
  EXPECT_GE(with_text, 3);
}

TEST(Sse, AnErrorInTheStreamIsQuoted) {
  SseChatReader reader;
  reader.Feed("data: {\"error\":{\"message\":\"model overloaded\",\"code\":503}}\n\n");
  Result<ChatResponse> r = reader.Finish();
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.status().message().find("model overloaded"), std::string::npos);
}

TEST(Streaming, TheReplyFieldIsDecodedAsItArrivesAndCutIntoSentences) {
  std::string json =
      R"({"proposal":null,"reply":"Your set speed is 30.5 MPH. It's \"fine\" \u00e0 la carte! OK?"})";
  JsonStringField field("reply");
  SentenceSplitter split;
  std::vector<std::string> sentences;
  for (char ch : json) {
    for (auto& s : split.Feed(field.Feed(std::string(1, ch)))) sentences.push_back(s);
  }
  ASSERT_TRUE(field.complete());
  if (auto last = split.Flush()) sentences.push_back(*last);
  ASSERT_EQ(sentences.size(), 3u);
  EXPECT_EQ(sentences[0], "Your set speed is 30.5 MPH.");
  EXPECT_EQ(sentences[1], "It's \"fine\" \xC3\xA0 la carte!");
  EXPECT_EQ(sentences[2], "OK?");
}

// The agent on the openai backend against a paced server.
struct Harness {
  explicit Harness(ChatTestServer::Handler handler, std::string record = "",
                   std::string replay = "")
      : server(std::move(handler)), vehicle(testing::DowntownTelemetry()) {
    OpenAiBackendOptions o;
    o.local_modules = MakeLocalModules;
    o.config.base_url = server.base_url();
    o.config.max_retries = 0;
    o.config.sleep = [](double) {};
    o.record_dir = std::move(record);
    o.replay_dir = std::move(replay);
    Result<OpenAiBackend> b = MakeOpenAiBackend(o);
    EXPECT_TRUE(b.ok()) << b.status().ToString();
    agent = std::make_unique<Agent>(std::move(b->modules), &vehicle, nullptr);
  }
  // Runs a turn; `sentences` gets what was passed on, with when.
  TurnTrace Say(const std::string& u, std::optional<SceneFacts> scene = std::nullopt) {
    sentences.clear();
    TurnInput in{u, scene, std::nullopt};
    in.on_sentence = [this](const std::string& s) {
      std::lock_guard<std::mutex> lock(mu);
      sentences.push_back(s);
    };
    return agent->RunTurn(in);
  }
  std::string Joined() const {
    std::string out;
    for (const auto& s : sentences) out += (out.empty() ? "" : " ") + s;
    return out;
  }
  ChatTestServer server;
  VirtualVehicle vehicle;
  std::unique_ptr<Agent> agent;
  std::mutex mu;
  std::vector<std::string> sentences;
};

TEST(Streaming, SentencesArriveBeforeTheTurnEndsAndMakeUpTheReply) {
  auto model = std::make_shared<testing::ScriptedChatModel>();
  Harness h(testing::PacedHandler(model, {0.05, 200}));
  TurnTrace t = h.Say("recommend a safe speed", testing::RainScene());
  ASSERT_FALSE(t.fell_back) << t.notes[0];
  EXPECT_EQ(h.Joined(), t.response);
  EXPECT_GE(t.streamed_sentences, 1);
  ASSERT_TRUE(t.first_sentence_ms.has_value());
  EXPECT_LT(*t.first_sentence_ms, t.modules["refiner"].ms + t.modules["responder"].ms);
  bool streamed_request = false;
  for (const auto& r : h.server.requests()) {
    nlohmann::json b = r.Json();
    if (testing::ModuleOf(b) == "responder") streamed_request = b.value("stream", false);
  }
  EXPECT_TRUE(streamed_request);
}

TEST(Streaming, ASentenceAboveThePolicyIsNeverPassedOn) {
  auto model = std::make_shared<testing::ScriptedChatModel>();
  model->override_reply = [](const std::string& module,
                             const nlohmann::json&) -> std::optional<CannedReply> {
    if (module != "responder") return std::nullopt;
    return testing::TextReply(
        R"({"reply":"The road is wet. I recommend 80 MPH here. Shall I?","proposal":{"name":"set_speed","arguments":{"speed":30}}})");
  };
  Harness h(testing::PacedHandler(model, {0.02, 500}));
  TurnTrace t = h.Say("recommend a safe speed", testing::RainScene());
  EXPECT_TRUE(t.fell_back);
  for (const auto& s : h.sentences) EXPECT_EQ(s.find("80"), std::string::npos) << s;
  // What cleared before the bad sentence was said; then the honest on-board answer.
  ASSERT_FALSE(h.sentences.empty());
  EXPECT_EQ(h.sentences[0], "The road is wet.");
  EXPECT_NE(h.Joined().find("answering on board. I recommend 30 MPH"), std::string::npos)
      << h.Joined();
}

TEST(Streaming, AServerThatRefusesStreamingIsAskedWithoutOnce) {
  auto model = std::make_shared<testing::ScriptedChatModel>();
  ChatTestServer::Handler refuses = [model](const ReceivedRequest& r) {
    if (r.Json().value("stream", false))
      return testing::ErrorReply(400, "stream is not supported by this server");
    return (*model)(r);
  };
  Harness h(refuses);
  TurnTrace first = h.Say("recommend a safe speed", testing::RainScene());
  EXPECT_FALSE(first.fell_back) << first.notes[0];
  EXPECT_EQ(h.Joined(), first.response);
  TurnTrace second = h.Say("what is my set speed");
  EXPECT_FALSE(second.fell_back);
  int streamed = 0;
  for (const auto& r : h.server.requests()) streamed += r.Json().value("stream", false);
  EXPECT_EQ(streamed, 1);  // the refused one, never again
}

TEST(Streaming, AStreamedSessionRecordedReplaysOfflineByteForByte) {
  testing::TempDir dir;
  const char* script[] = {"recommend a safe speed", "make it 25 instead", "what is my set speed",
                          "how is the road ahead"};
  std::vector<std::string> live, offline;
  {
    auto model = std::make_shared<testing::ScriptedChatModel>();
    Harness h(testing::PacedHandler(model, {0.01, 1000}), dir.path());
    for (const char* u : script) {
      TurnTrace t = h.Say(u, testing::RainScene());
      EXPECT_GE(t.streamed_sentences, 1) << u;
      live.push_back(h.Joined() + "|" + nlohmann::json(t)["response"].dump());
    }
  }
  Harness replay([](const ReceivedRequest&) { return testing::ErrorReply(500, "offline"); }, "",
                 dir.path());
  for (const char* u : script) {
    TurnTrace t = replay.Say(u, testing::RainScene());
    EXPECT_FALSE(t.fell_back) << u;
    offline.push_back(replay.Joined() + "|" + nlohmann::json(t)["response"].dump());
  }
  EXPECT_EQ(offline, live);
  EXPECT_TRUE(replay.server.requests().empty());
}

}  // namespace
}  // namespace scadas
