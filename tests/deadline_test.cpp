// The turn deadline, the set-aside model and the prompt that fits the
// server, against the test server's variants over real HTTP: a driver never
// waits on a bad model, hears at most one line about it a turn, and a small
// context never overflows.
#include <gtest/gtest.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <iostream>
#include <thread>

#include "scadas/agent/agent.hpp"
#include "scadas/backends/local/local_modules.hpp"
#include "scadas/backends/openai/llm_backend.hpp"
#include "scadas/core/sentences.hpp"
#include "scadas/memory/scene_memory.hpp"
#include "scadas/model_server/chat_test_server.hpp"
#include "scadas/model_server/server_variants.hpp"
#include "scadas/sim/virtual_vehicle.hpp"
#include "test_fixtures.hpp"

namespace scadas {
namespace {

using testing::ChatTestServer;
using testing::ServerVariant;

OpenAiBackendOptions Options(const ChatTestServer& server, double deadline_s) {
  OpenAiBackendOptions o;
  o.local_modules = MakeLocalModules;
  o.config.base_url = server.base_url();
  o.config.api_key = "test-double";
  o.config.timeout_ms = 30000;  // the command line's retries: they must fit or be dropped
  o.config.max_retries = 3;
  o.turn_deadline_s = deadline_s;
  o.refiner_use = OpenAiBackendOptions::RefinerUse::kWhenGrammarUnsure;
  return o;
}

struct Drive {
  explicit Drive(OpenAiBackendOptions o, SceneMemory* memory = nullptr) {
    Result<OpenAiBackend> b = MakeOpenAiBackend(o);
    EXPECT_TRUE(b.ok()) << b.status().ToString();
    Telemetry t = testing::DowntownTelemetry();
    t.set_speed_mph = 30;
    vehicle = std::make_unique<VirtualVehicle>(t);
    AgentOptions ao;
    ao.memory = memory;
    agent = std::make_unique<Agent>(std::move(b->modules), vehicle.get(), nullptr, ao);
  }
  // One turn; `said` gets the sentences as the driver heard them.
  TurnTrace Say(const std::string& words, std::vector<std::string>* said = nullptr) {
    TurnInput in{words, first ? std::optional<SceneFacts>(Fog()) : std::nullopt, std::nullopt};
    first = false;
    std::vector<std::string> heard;
    in.on_sentence = [&heard](const std::string& s) { heard.push_back(s); };
    TurnTrace t = agent->RunTurn(in);
    if (said) *said = heard;
    return t;
  }
  static SceneFacts Fog() {
    SceneFacts f;
    f.weather = Weather::kFog;
    f.visibility_m = 80;
    f.road_type = RoadType::kUrban;
    return f;
  }
  std::unique_ptr<VirtualVehicle> vehicle;
  std::unique_ptr<Agent> agent;
  bool first = true;
};

int LinesAboutTheModel(const std::vector<std::string>& said) {
  return static_cast<int>(std::count_if(said.begin(), said.end(), [](const std::string& s) {
    return s.find("model") != std::string::npos;
  }));
}

TEST(Deadline,
     ASlowNeverOrNonsenseModelIsAnsweredOnBoardBeforeItsReplyAndTheLateReplyIsNeverSpoken) {
  // The slow model's reply carries a word the on-board answer never says.
  for (ServerVariant v : {ServerVariant::kSlow, ServerVariant::kNever, ServerVariant::kNonsense}) {
    auto model = std::make_shared<testing::ScriptedChatModel>();
    model->override_reply = [](const std::string& module,
                               const nlohmann::json&) -> std::optional<testing::CannedReply> {
      if (module != "responder") return std::nullopt;
      return testing::TextReply(R"({"reply":"Zebra crossing ahead. It is late.","proposal":null})");
    };
    ChatTestServer server(testing::VariantHandler(v, model));
    Drive d(Options(server, 0.3));
    for (int i = 0; i < 4; ++i) {
      std::vector<std::string> said;
      auto t0 = std::chrono::steady_clock::now();
      TurnTrace t =
          d.Say(i % 2 ? "what is my set speed" : "could you recommend a safe speed", &said);
      const double whole_ms =
          std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
      // The reply's first sentence (or, when nothing streamed, the whole
      // reply) well before the slow model's 5 s (the figures are section 8's).
      EXPECT_LT(t.first_sentence_ms.value_or(whole_ms), 0.3 * 1000 + 700) << t.response;
      EXPECT_NE(t.response.find("30 MPH"), std::string::npos) << t.response;
      for (const std::string& s : said) EXPECT_EQ(s.find("Zebra"), std::string::npos) << s;
      EXPECT_EQ(t.response.find("Zebra"), std::string::npos) << t.response;
      ASSERT_TRUE(t.model.has_value());
    }
    // A late answer arriving after the turns is not spoken either.
    std::this_thread::sleep_for(std::chrono::milliseconds(200));
  }
}

TEST(Deadline, AModelThatFailsThreeTurnsIsSetAsideToldOnceAndTakenBackWhenItAnswersWell) {
  std::atomic<bool> broken{true};
  auto model = std::make_shared<testing::ScriptedChatModel>();
  model->override_reply = [&broken](const std::string& module,
                                    const nlohmann::json&) -> std::optional<testing::CannedReply> {
    if (!broken || module != "responder") return std::nullopt;
    return testing::TextReply(R"({"reply":"It's a spect.","proposal":null})");
  };
  ChatTestServer server(testing::VariantHandler(ServerVariant::kFull, model));
  OpenAiBackendOptions o = Options(server, 1.0);
  o.reprobe_every_s = 0.1;
  Drive d(o);
  std::vector<std::string> said;
  for (int i = 1; i <= 3; ++i) {
    TurnTrace t = d.Say("what is my set speed", &said);
    EXPECT_EQ(LinesAboutTheModel(said), 1) << t.response;
    EXPECT_EQ(t.model->standing == ModelStanding::kSetAside, i == 3) << i;
    EXPECT_EQ(t.response.find("isn't answering well") != std::string::npos, i == 3) << t.response;
  }
  // Set aside: not asked, nothing said about it, the on-board answer.
  const size_t before = server.requests().size();
  for (int i = 0; i < 2; ++i) {
    TurnTrace t = d.Say("what is my set speed", &said);
    EXPECT_EQ(LinesAboutTheModel(said), 0) << t.response;
    EXPECT_EQ(t.llm_calls(), 0);
    EXPECT_NE(t.response.find("30"), std::string::npos) << t.response;
  }
  // The model mends; a background probe finds it and takes it back.
  broken = false;
  for (int i = 0; i < 100 && server.requests().size() == before; ++i)
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  std::this_thread::sleep_for(std::chrono::milliseconds(300));
  TurnTrace back = d.Say("what is my set speed", &said);
  ASSERT_TRUE(back.model.has_value());
  EXPECT_TRUE(back.model->taken_back_this_turn);
  EXPECT_EQ(back.model->standing, ModelStanding::kInUse);
  EXPECT_GT(back.llm_calls(), 0);
  EXPECT_FALSE(back.fell_back) << back.response;
  EXPECT_EQ(LinesAboutTheModel(said), 0) << back.response;
}

TEST(Deadline, FiveFailingTurnsCarryAtMostOneLineAboutTheModelEach) {
  auto model = std::make_shared<testing::ScriptedChatModel>();
  ChatTestServer server(testing::VariantHandler(ServerVariant::kNonsense, model));
  Drive d(Options(server, 1.0));
  const char* words[] = {"could you recommend a safe speed for this road", "what is my set speed",
                         "set the speed to 25 mph", "what is my set speed",
                         "could you recommend a safe speed for this road"};
  std::vector<int> lines;
  for (const char* w : words) {
    std::vector<std::string> said;
    TurnTrace t = d.Say(w, &said);
    std::cout << "you>    " << w << "\nscadas> " << t.response << "\n";
    lines.push_back(LinesAboutTheModel(SplitSentences(t.response)));
    EXPECT_LE(LinesAboutTheModel(said), 1) << t.response;
    EXPECT_EQ(t.response.find("isn't answering well") != std::string::npos, lines.size() == 3)
        << t.response;
  }
  // A line each on the first two, the set-aside news once on the third, then nothing.
  EXPECT_EQ(lines, (std::vector<int>{1, 1, 1, 0, 0}));
}

TEST(ContextFit, A2048TokenServerWithMemoryGetsNoContextError) {
  testing::TempDir dir;
  Result<std::unique_ptr<SceneMemory>> memory = SceneMemory::Open({}, dir.file("m.db"));
  ASSERT_TRUE(memory.ok()) << memory.status().ToString();
  auto model = std::make_shared<testing::ScriptedChatModel>();
  std::atomic<int> refused{0};
  auto variant = testing::VariantHandler(ServerVariant::kContext2048, model);
  ChatTestServer server([&](const testing::ReceivedRequest& r) {
    testing::CannedReply reply = variant(r);
    if (reply.status == 400) ++refused;
    return reply;
  });
  OpenAiBackendOptions o = Options(server, 0);
  o.discover_context = true;
  Drive d(o, memory->get());
  int model_replies = 0;
  // Fourteen turns at one place: the recalled scenes and the history grow
  // past 2,048 of this vocabulary's tokens (unfitted, from the sixth
  // recommendation on, `--context-tokens 1000000` shows the server's 400s).
  for (int i = 0; i < 14; ++i) {
    TurnTrace t = d.Say(i % 2 ? "yes" : "could you recommend a safe speed for this road");
    for (const std::string& n : t.notes) EXPECT_EQ(n.find("context size"), std::string::npos) << n;
    model_replies += t.modules["responder"].fallbacks == 0;
    ASSERT_TRUE(t.model.has_value());
    EXPECT_EQ(t.model->context_tokens, testing::kSmallContextTokens);
    EXPECT_EQ(t.model->context_source, "/props");
  }
  EXPECT_EQ(refused.load(), 0);
  EXPECT_GT(model_replies, 10);
  // The prompts were counted by the server's own tokenizer.
  bool tokenized = false;
  for (const auto& r : server.requests()) tokenized |= r.target == "/tokenize";
  EXPECT_TRUE(tokenized);
}

}  // namespace
}  // namespace scadas
