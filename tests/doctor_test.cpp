// `scadas doctor` against the test server in each of its variants, and the
// agent against the same variants: what a real server lacks costs a module
// its model, never the turn.
#include <gtest/gtest.h>
#include <sys/wait.h>

#include <cstdio>
#include <map>
#include <nlohmann/json.hpp>

#include "scadas/agent/agent.hpp"
#include "scadas/backends/local/local_modules.hpp"
#include "scadas/backends/openai/llm_backend.hpp"
#include "scadas/backends/openai/server_probe.hpp"
#include "scadas/model_server/chat_test_server.hpp"
#include "scadas/model_server/server_variants.hpp"
#include "scadas/sim/camera_renderer.hpp"
#include "scadas/sim/virtual_vehicle.hpp"
#include "scadas/vision/local_scene_analyzer.hpp"
#include "test_fixtures.hpp"

namespace scadas {
namespace {

using testing::ChatTestServer;
using testing::ServerVariant;

struct CliRun {
  int code = -1;
  std::string out;
};

CliRun Scadas(const std::string& args) {
  std::string cmd = std::string(SCADAS_BINARY) + " " + args + " 2>/dev/null";
  CliRun r;
  FILE* p = popen(cmd.c_str(), "r");
  char buf[4096];
  size_t n;
  while ((n = fread(buf, 1, sizeof buf, p)) > 0) r.out.append(buf, n);
  int status = pclose(p);
  r.code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  return r;
}

// check name -> ok, from `scadas doctor --json`.
std::map<std::string, bool> Checks(const nlohmann::json& report) {
  std::map<std::string, bool> out;
  for (const auto& c : report["checks"]) out[c["name"]] = c["ok"];
  return out;
}

std::string AgentDoes(const nlohmann::json& report, const std::string& name) {
  for (const auto& c : report["checks"]) {
    if (c["name"] == name) return c["agent_does"];
  }
  return "";
}

TEST(Doctor, EachTestServerVariantShowsWhatItLacksAndWhatTheAgentDoes) {
  // variant -> the one check that fails (none for "full").
  const std::map<std::string, std::string> lacks = {{"full", ""},
                                                    {"no-tools", "tools"},
                                                    {"ignores-format", "json_schema"},
                                                    {"no-images", "images"},
                                                    {"no-streaming", "streaming"},
                                                    {"no-usage", "usage"}};
  for (const auto& [variant, missing] : lacks) {
    CliRun r = Scadas("--backend openai doctor --json --test-server " + variant);
    ASSERT_EQ(r.code, 0) << variant << ": " << r.out;
    nlohmann::json j = nlohmann::json::parse(r.out, nullptr, false);
    ASSERT_FALSE(j.is_discarded()) << r.out;
    EXPECT_EQ(j["test_server"], variant);
    EXPECT_TRUE(j["usable"].get<bool>()) << variant;
    EXPECT_GT(j["round_trip_ms"].get<double>(), 0) << variant;
    EXPECT_FALSE(j["models"].empty()) << variant;
    std::map<std::string, bool> checks = Checks(j);
    for (const char* name :
         {"reachable", "models", "chat", "usage", "tools", "json_schema", "images", "streaming"}) {
      ASSERT_TRUE(checks.count(name)) << variant << " " << name;
      EXPECT_EQ(checks[name], name != missing) << variant << " " << name;
    }
  }
  // What the agent does is said for what fails.
  CliRun no_images = Scadas("--backend openai doctor --json --test-server no-images");
  EXPECT_NE(AgentDoes(nlohmann::json::parse(no_images.out), "images").find("local analyser"),
            std::string::npos);
  CliRun no_tools = Scadas("--backend openai doctor --test-server no-tools");
  EXPECT_NE(no_tools.out.find("tools"), std::string::npos) << no_tools.out;
  EXPECT_NE(no_tools.out.find("--jinja"), std::string::npos) << no_tools.out;
  EXPECT_NE(no_tools.out.find("the actuator decides on board"), std::string::npos) << no_tools.out;
}

TEST(Doctor, AServerThatIsNotThereIsExitOneAndABadVariantExitTwo) {
  std::string url;
  {
    ChatTestServer gone([](const testing::ReceivedRequest&) { return testing::TextReply("x"); });
    url = gone.base_url();
  }
  CliRun r = Scadas("--backend openai --base-url " + url + " doctor --json --timeout-ms 2000");
  EXPECT_EQ(r.code, 1) << r.out;
  nlohmann::json j = nlohmann::json::parse(r.out, nullptr, false);
  ASSERT_FALSE(j.is_discarded()) << r.out;
  EXPECT_FALSE(j["usable"].get<bool>());
  EXPECT_FALSE(Checks(j)["reachable"]);
  EXPECT_EQ(Scadas("--backend openai doctor --test-server bogus").code, 2);
}

// --- the agent against the variants ---------------------------------------

struct Harness {
  explicit Harness(ServerVariant v)
      : server(testing::VariantHandler(v, std::make_shared<testing::ScriptedChatModel>())),
        vehicle(testing::DowntownTelemetry()) {
    OpenAiBackendOptions o;
    o.local_modules = MakeLocalModules;
    o.config.base_url = server.base_url();
    o.config.max_retries = 0;
    o.config.sleep = [](double) {};
    o.local_vision = [] { return MakeLocalSceneAnalyzer(); };
    Result<OpenAiBackend> b = MakeOpenAiBackend(o);
    EXPECT_TRUE(b.ok()) << b.status().ToString();
    vision = std::move(b->vision);
    agent = std::make_unique<Agent>(std::move(b->modules), &vehicle, vision.get());
  }
  int Requests(const char* module) {
    int n = 0;
    for (const auto& r : server.requests()) n += testing::ModuleOf(r.Json()) == module;
    return n;
  }
  ChatTestServer server;
  VirtualVehicle vehicle;
  std::unique_ptr<SceneAnalyzer> vision;
  std::unique_ptr<Agent> agent;
};

TEST(RealServers, AServerWithoutToolsLeavesTheActuatorToTheLocalRulesSaidOnce) {
  Harness h(ServerVariant::kNoTools);
  h.agent->RunTurn({"recommend a safe speed", testing::RainScene(), std::nullopt});
  TurnTrace yes = h.agent->RunTurn({"yes", std::nullopt, std::nullopt});
  ASSERT_TRUE(yes.command && yes.command->ok) << yes.response;
  ASSERT_EQ(yes.notes.size(), 1u);
  EXPECT_NE(yes.notes[0].find("takes no tools"), std::string::npos) << yes.notes[0];
  EXPECT_NE(yes.notes[0].find("from now on"), std::string::npos) << yes.notes[0];
  // The next decision asks the server nothing and notes nothing.
  h.agent->RunTurn({"keep more distance", std::nullopt, std::nullopt});
  TurnTrace again = h.agent->RunTurn({"yes", std::nullopt, std::nullopt});
  ASSERT_TRUE(again.command && again.command->ok) << again.response;
  EXPECT_TRUE(again.notes.empty()) << again.notes[0];
  EXPECT_EQ(h.Requests("actuator"), 1);
  EXPECT_EQ(again.response.find("on board"), std::string::npos) << again.response;
  EXPECT_EQ(
      yes.response.rfind("The model server can't call functions, so I apply changes on board.", 0),
      0u)
      << yes.response;
}

TEST(RealServers, AServerWithoutImagesLeavesTheCameraToTheLocalAnalyserSaidOnce) {
  Harness h(ServerVariant::kNoImages);
  Result<SyntheticFrame> place = SyntheticScenarioFrame("downtown", Weather::kRain, false, 0);
  ASSERT_TRUE(place.ok());
  Result<RenderedFrame> frame = RenderCameraFrame(place->view);
  ASSERT_TRUE(frame.ok());
  const char* ask = "what's a safe speed in this weather";
  TurnTrace first = h.agent->RunTurn({ask, std::nullopt, frame->jpeg});
  ASSERT_TRUE(first.scene.has_value()) << first.response;
  EXPECT_EQ(first.scene_source, "vision");  // the local analyser's reading
  EXPECT_EQ(
      first.response.rfind("The model server takes no images, so I read the camera on board.", 0),
      0u)
      << first.response;
  EXPECT_EQ(first.modules["vision"].fallbacks, 1);
  TurnTrace second = h.agent->RunTurn({"how is the road ahead", std::nullopt, frame->jpeg});
  ASSERT_TRUE(second.scene.has_value());
  EXPECT_EQ(second.response.find("images"), std::string::npos) << second.response;
  EXPECT_EQ(second.modules["vision"].fallbacks, 0);
  EXPECT_EQ(h.Requests("vision"), 1);
}

TEST(RealServers, AServerWithoutUsageStillHasItsTokensCounted) {
  Harness h(ServerVariant::kNoUsage);
  TurnTrace t = h.agent->RunTurn({"recommend a safe speed", testing::RainScene(), std::nullopt});
  EXPECT_FALSE(t.fell_back) << t.notes[0];
  EXPECT_GT(t.modules["responder"].tokens_in, 100);
  EXPECT_GT(t.modules["responder"].tokens_out, 5);
}

TEST(RealServers, NumericErrorCodesAndErrorsSentWithOkAreQuoted) {
  ChatTestServer server([](const testing::ReceivedRequest&) {
    return testing::CannedReply{
        200, R"({"error":{"code":503,"message":"Loading model"}})", {}, 0, false, {}};
  });
  LlmConfig c;
  c.base_url = server.base_url();
  c.max_retries = 0;
  Result<ChatResponse> r = MakeHttpLlmClient(c)->Complete(ChatRequest{});
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.status().message().find("Loading model"), std::string::npos) << r.status().message();
  ChatTestServer coded([](const testing::ReceivedRequest&) {
    return testing::CannedReply{400, R"({"error":{"code":400}})", {}, 0, false, {}};
  });
  c.base_url = coded.base_url();
  r = MakeHttpLlmClient(c)->Complete(ChatRequest{});
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.status().message().find("error code 400"), std::string::npos) << r.status().message();
}

}  // namespace
}  // namespace scadas
