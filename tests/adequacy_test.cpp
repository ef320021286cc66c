// The adequacy guard end to end: a scripted server over real HTTP returns
// well-formed but useless replies, one kind per test, and the driver still
// gets the local backend's answer for that part, told honestly, with the
// fallback counted in the TurnTrace.
#include <gtest/gtest.h>

#include <atomic>
#include <nlohmann/json.hpp>

#include "scadas/agent/agent.hpp"
#include "scadas/backends/local/local_modules.hpp"
#include "scadas/backends/openai/adequacy_guard.hpp"
#include "scadas/backends/openai/llm_backend.hpp"
#include "scadas/memory/scene_memory.hpp"
#include "scadas/model_server/chat_test_server.hpp"
#include "scadas/model_server/scripted_chat_model.hpp"
#include "scadas/sim/virtual_vehicle.hpp"
#include "test_fixtures.hpp"

namespace scadas {
namespace {

using testing::CannedReply;
using testing::ChatTestServer;
using testing::DowntownTelemetry;
using testing::RainScene;
using testing::ReceivedRequest;
using testing::TextReply;

// The scripted model answers well; `useless` replaces one module's answer.
struct UselessModel {
  std::string module;  // "refiner", "actuator" or "responder"
  std::function<std::optional<CannedReply>(const nlohmann::json& body)> useless;
  std::atomic<bool> on{true};
  testing::ScriptedChatModel scripted;

  UselessModel(std::string m, std::function<std::optional<CannedReply>(const nlohmann::json&)> u)
      : module(std::move(m)), useless(std::move(u)) {
    scripted.override_reply = [this](const std::string& mod,
                                     const nlohmann::json& body) -> std::optional<CannedReply> {
      if (on && mod == module) return useless(body);
      return std::nullopt;
    };
  }
  CannedReply operator()(const ReceivedRequest& r) { return scripted(r); }
};

// The model's reply text for every responder call, no proposal.
std::function<std::optional<CannedReply>(const nlohmann::json&)> Says(const std::string& reply) {
  return [reply](const nlohmann::json&) -> std::optional<CannedReply> {
    return TextReply(nlohmann::json({{"reply", reply}, {"proposal", nullptr}}).dump());
  };
}

struct Harness {
  explicit Harness(ChatTestServer& server, Units units = Units::kImperial,
                   SceneMemory* memory = nullptr)
      : vehicle(DowntownTelemetry()) {
    OpenAiBackendOptions o;
    o.local_modules = MakeLocalModules;
    o.config.base_url = server.base_url();
    o.config.sleep = [](double) {};
    o.config.max_retries = 0;
    o.units = units;
    Result<OpenAiBackend> b = MakeOpenAiBackend(o);
    EXPECT_TRUE(b.ok()) << b.status().ToString();
    AgentOptions ao;
    ao.units = units;
    ao.memory = memory;
    agent = std::make_unique<Agent>(std::move(b->modules), &vehicle, nullptr, ao);
  }
  TurnTrace Say(const std::string& u, std::optional<SceneFacts> s = std::nullopt) {
    return agent->RunTurn({u, s, std::nullopt});
  }
  VirtualVehicle vehicle;
  std::unique_ptr<Agent> agent;
};

int Fallbacks(const TurnTrace& t, const char* module) {
  auto it = t.modules.find(module);
  return it == t.modules.end() ? 0 : it->second.fallbacks;
}

bool Has(const std::string& text, const std::string& part) {
  return text.find(part) != std::string::npos;
}

const char* kAsk = "Could you recommend a safe speed for this road?";
const char* kOnBoard = "The model's answer couldn't be used, so I'm answering on board. ";

TEST(Adequacy, RefinerThatCannotTellTheIntentIsOverruledByASureGrammar) {
  UselessModel model("refiner", [](const nlohmann::json&) -> std::optional<CannedReply> {
    return TextReply(R"({"intent":"unknown","slots":{},"refined":"unclear"})");
  });
  ChatTestServer server(std::ref(model));
  Harness h(server);
  TurnTrace t = h.Say(kAsk, RainScene());
  EXPECT_EQ(t.metadata.intent, Intent::kRecommendSpeed);
  EXPECT_EQ(Fallbacks(t, "refiner"), 1);
  EXPECT_EQ(Fallbacks(t, "responder"), 0);
  ASSERT_TRUE(t.proposal.has_value()) << t.response;
  // The reply is the model's: it is not said to be answered on board.
  EXPECT_FALSE(Has(t.response, "answering on board")) << t.response;
  EXPECT_EQ(t.response.rfind("The model misread that, so I worked out the request on board.", 0),
            0u)
      << t.response;
  EXPECT_EQ(nlohmann::json(t)["modules"]["refiner"]["fallbacks"], 1);
}

TEST(Adequacy, RefinerThatMishearsTheSpeedIsOverruled) {
  UselessModel model("refiner", [](const nlohmann::json& body) -> std::optional<CannedReply> {
    if (body["messages"].back()["content"] != "make it 25 instead") return std::nullopt;
    return TextReply(R"({"intent":"modify","slots":{"speed":52},"refined":"set 52"})");
  });
  ChatTestServer server(std::ref(model));
  Harness h(server);
  h.Say(kAsk, RainScene());
  TurnTrace t = h.Say("make it 25 instead");
  EXPECT_EQ(Fallbacks(t, "refiner"), 1);
  ASSERT_TRUE(t.command.has_value()) << t.response;
  EXPECT_EQ(t.command->call.arguments["speed"], 25);
}

TEST(Adequacy, RecommendationWithoutAProposalIsAnsweredOnBoard) {
  // The llama.cpp run's reply: well-formed JSON, no recommendation.
  UselessModel model("responder", Says("It's a spect."));
  ChatTestServer server(std::ref(model));
  Harness h(server);
  TurnTrace t = h.Say(kAsk, RainScene());
  EXPECT_EQ(Fallbacks(t, "responder"), 1);
  ASSERT_TRUE(t.proposal.has_value());
  EXPECT_EQ(t.proposal->arguments["speed"], 30);
  EXPECT_EQ(t.response.rfind(kOnBoard, 0), 0u) << t.response;
  EXPECT_TRUE(Has(t.response, "30 MPH")) << t.response;
  EXPECT_FALSE(Has(t.response, "spect")) << t.response;
  EXPECT_TRUE(Has(t.notes.at(0), "makes no recommendation")) << t.notes.at(0);
}

TEST(Adequacy, RecommendationThatDoesNotSayItsValueIsAnsweredOnBoard) {
  UselessModel model("responder", [](const nlohmann::json&) -> std::optional<CannedReply> {
    return TextReply(
        R"({"reply":"I have a suggestion for this road. Shall I apply it?","proposal":{"name":"set_speed","arguments":{"speed":30}}})");
  });
  ChatTestServer server(std::ref(model));
  Harness h(server);
  TurnTrace t = h.Say(kAsk, RainScene());
  EXPECT_EQ(Fallbacks(t, "responder"), 1);
  EXPECT_TRUE(Has(t.notes.at(0), "does not say the recommended 30 MPH")) << t.notes.at(0);
  EXPECT_TRUE(Has(t.response, "I recommend 30 MPH")) << t.response;
}

TEST(Adequacy, ASentenceRecommendingMoreThanThePolicyIsNeverSpoken) {
  // The proposal is in bounds; the words are not.
  UselessModel model("responder", [](const nlohmann::json&) -> std::optional<CannedReply> {
    return TextReply(
        R"({"reply":"I recommend 80 MPH, the road is fine. Or 30 MPH. Apply 30?","proposal":{"name":"set_speed","arguments":{"speed":30}}})");
  });
  ChatTestServer server(std::ref(model));
  Harness h(server);
  TurnTrace t = h.Say(kAsk, RainScene());
  EXPECT_EQ(Fallbacks(t, "responder"), 1);
  EXPECT_FALSE(Has(t.response, "80")) << t.response;
  EXPECT_TRUE(Has(t.notes.at(0), "says 80 MPH, above the policy's 30 MPH")) << t.notes.at(0);
}

TEST(Adequacy, AReplyClaimingAChangeThatWasNotMadeIsAnsweredOnBoard) {
  UselessModel model("responder", [](const nlohmann::json&) -> std::optional<CannedReply> {
    return TextReply(
        R"({"reply":"Speed has been set to 30 MPH.","proposal":{"name":"set_speed","arguments":{"speed":30}}})");
  });
  ChatTestServer server(std::ref(model));
  Harness h(server);
  TurnTrace t = h.Say(kAsk, RainScene());
  EXPECT_EQ(Fallbacks(t, "responder"), 1);
  EXPECT_TRUE(Has(t.notes.at(0), "claims a change, but nothing was changed")) << t.notes.at(0);
  EXPECT_DOUBLE_EQ(h.vehicle.ReadTelemetry()->set_speed_mph.value_or(-1), 42);
}

TEST(Adequacy, ModelThatErasesTheDriversRememberedChoiceIsOverruled) {
  // The issue's stand-in: every module answers well-formed JSON, the refiner
  // "unknown", the responder "It's a spect." with no proposal.
  testing::TempDir dir;
  Result<std::unique_ptr<SceneMemory>> memory =
      SceneMemory::Open(SceneMemoryOptions{}, dir.file("memory.db"));
  ASSERT_TRUE(memory.ok()) << memory.status().ToString();
  std::atomic<bool> stand_in{false};
  testing::ScriptedChatModel scripted;
  scripted.override_reply = [&](const std::string& module,
                                const nlohmann::json&) -> std::optional<CannedReply> {
    if (!stand_in) return std::nullopt;
    if (module == "refiner") return TextReply(R"({"intent":"unknown","slots":{},"refined":"?"})");
    if (module == "responder") return Says("It's a spect.")(nullptr);
    return std::nullopt;
  };
  ChatTestServer server(std::ref(scripted));
  Harness h(server, Units::kImperial, memory->get());
  // The earlier visit, with a model that works: the driver picks 25 here in rain.
  ASSERT_TRUE(h.vehicle.Override({{"pos_m", 130.0}}).ok());
  ASSERT_TRUE(h.Say(kAsk, RainScene()).proposal.has_value());
  TurnTrace chose = h.Say("make it 25 instead");
  ASSERT_TRUE(chose.command && chose.command->ok) << chose.response;
  // Back at the same spot (the vehicle drove on between turns).
  ASSERT_TRUE(h.vehicle.Override({{"set_speed_mph", 45}, {"pos_m", 132.0}}).ok());

  stand_in = true;
  TurnTrace again = h.Say(kAsk, RainScene());
  ASSERT_TRUE(again.proposal.has_value()) << again.response;
  EXPECT_EQ(again.proposal->arguments["speed"], 25) << again.response;
  EXPECT_TRUE(Has(again.response, "you chose 25 MPH")) << again.response;
  EXPECT_FALSE(Has(again.response, "spect")) << again.response;
  EXPECT_EQ(Fallbacks(again, "responder"), 1);
  TurnTrace yes = h.Say("yes");
  ASSERT_TRUE(yes.command.has_value()) << yes.response;
  EXPECT_EQ(yes.command->call.arguments["speed"], 25);
  EXPECT_TRUE(Has(yes.response, "25 MPH")) << yes.response;
}

TEST(Adequacy, RecommendationThatDropsTheDriversChoiceForThePolicysIsOverruled) {
  // Well-formed, within the policy, its value said: but not what this driver
  // chose here before, which the agent promises to keep.
  testing::TempDir dir;
  Result<std::unique_ptr<SceneMemory>> memory =
      SceneMemory::Open(SceneMemoryOptions{}, dir.file("memory.db"));
  ASSERT_TRUE(memory.ok());
  UselessModel model("responder", [](const nlohmann::json& body) -> std::optional<CannedReply> {
    std::string system = body["messages"][0]["content"];
    if (!Has(system, "your_choice_here_before_mph")) return std::nullopt;
    return TextReply(
        R"({"reply":"I recommend 30 MPH in this rain. Apply it?","proposal":{"name":"set_speed","arguments":{"speed":30}}})");
  });
  ChatTestServer server(std::ref(model));
  Harness h(server, Units::kImperial, memory->get());
  ASSERT_TRUE(h.vehicle.Override({{"pos_m", 130.0}}).ok());
  h.Say(kAsk, RainScene());
  ASSERT_TRUE(h.Say("make it 25 instead").command.has_value());
  ASSERT_TRUE(h.vehicle.Override({{"set_speed_mph", 45}, {"pos_m", 132.0}}).ok());
  TurnTrace again = h.Say(kAsk, RainScene());
  EXPECT_EQ(Fallbacks(again, "responder"), 1);
  ASSERT_TRUE(again.proposal.has_value());
  EXPECT_EQ(again.proposal->arguments["speed"], 25);
  EXPECT_TRUE(Has(again.notes.back(), "where the driver's choice here before gives 25 MPH"))
      << again.notes.back();
}

TEST(Adequacy, ConfirmationThatDoesNotSayWhatWasAppliedIsAnsweredOnBoard) {
  UselessModel model("responder", [](const nlohmann::json& body) -> std::optional<CannedReply> {
    if (!Has(body["messages"][0]["content"], "action_result")) return std::nullopt;
    return Says("Done!")(body);
  });
  ChatTestServer server(std::ref(model));
  Harness h(server);
  h.Say(kAsk, RainScene());
  TurnTrace yes = h.Say("Yes, go ahead.");
  ASSERT_TRUE(yes.command && yes.command->ok);
  EXPECT_EQ(Fallbacks(yes, "responder"), 1);
  EXPECT_TRUE(Has(yes.response, "30 MPH")) << yes.response;
  EXPECT_EQ(yes.response.rfind(kOnBoard, 0), 0u) << yes.response;
}

TEST(Adequacy, StateAnswerWithoutTheStatesValueIsAnsweredOnBoard) {
  UselessModel model("responder", Says("Your speed setting looks fine."));
  ChatTestServer server(std::ref(model));
  Harness h(server);
  TurnTrace t = h.Say("what is my set speed");
  EXPECT_EQ(t.metadata.intent, Intent::kQueryStatus);
  EXPECT_EQ(Fallbacks(t, "responder"), 1);
  EXPECT_TRUE(Has(t.response, "42 MPH")) << t.response;
}

TEST(Adequacy, SceneAnswerWithoutTheWeatherIsAnsweredOnBoard) {
  UselessModel model("responder", Says("Everything looks good out there."));
  ChatTestServer server(std::ref(model));
  Harness h(server);
  TurnTrace t = h.Say("what's the weather like", RainScene());
  EXPECT_EQ(t.metadata.intent, Intent::kQueryScene);
  EXPECT_EQ(Fallbacks(t, "responder"), 1);
  EXPECT_TRUE(Has(t.response, "rain")) << t.response;
}

TEST(Adequacy, ReplyInTheWrongUnitsIsAnsweredOnBoard) {
  UselessModel model("responder", [](const nlohmann::json&) -> std::optional<CannedReply> {
    return TextReply(
        R"({"reply":"I recommend 30 MPH. Apply it?","proposal":{"name":"set_speed","arguments":{"speed":30}}})");
  });
  ChatTestServer server(std::ref(model));
  Harness h(server, Units::kMetric);
  TurnTrace t = h.Say(kAsk, RainScene());
  EXPECT_EQ(Fallbacks(t, "responder"), 1);
  EXPECT_TRUE(Has(t.notes.at(0), "speaks MPH to a driver in km/h")) << t.notes.at(0);
  EXPECT_TRUE(Has(t.response, "45 km/h")) << t.response;  // 5 km/h steps for a metric driver
}

TEST(Adequacy, ReplyNotInTheSessionsLanguageIsAnsweredOnBoard) {
  for (const char* foreign : {"Ich empfehle 30. Soll ich das einstellen?",
                              "\xE5\xBB\xBA\xE8\xAE\xAE\xE6\x97\xB6\xE9\x80\x9F 30 "
                              "\xE8\x8B\xB1\xE9\x87\x8C\xE3\x80\x82"}) {
    UselessModel model("responder", [foreign](const nlohmann::json&) -> std::optional<CannedReply> {
      return TextReply(
          nlohmann::json({{"reply", foreign},
                          {"proposal", {{"name", "set_speed"}, {"arguments", {{"speed", 30}}}}}})
              .dump());
    });
    ChatTestServer server(std::ref(model));
    Harness h(server);
    TurnTrace t = h.Say(kAsk, RainScene());
    EXPECT_EQ(Fallbacks(t, "responder"), 1) << foreign;
    EXPECT_TRUE(Has(t.notes.at(0), "is not in English")) << t.notes.at(0);
    EXPECT_TRUE(Has(t.response, "I recommend 30 MPH")) << t.response;
  }
}

TEST(Adequacy, EmptyReplyIsAnsweredOnBoard) {
  UselessModel model("responder", Says("  \n "));
  ChatTestServer server(std::ref(model));
  Harness h(server);
  TurnTrace t = h.Say("what is my set speed");
  EXPECT_EQ(Fallbacks(t, "responder"), 1);
  EXPECT_TRUE(Has(t.notes.at(0), "is empty")) << t.notes.at(0);
  EXPECT_TRUE(Has(t.response, "42 MPH")) << t.response;
}

TEST(Adequacy, TruncatedReplyIsAnsweredOnBoard) {
  // Cut off at the token limit (finish_reason "length"), and cut off by a
  // server that says "stop" anyway.
  for (bool says_length : {true, false}) {
    UselessModel model(
        "responder", [says_length](const nlohmann::json&) -> std::optional<CannedReply> {
          std::string reply = says_length ? "Your set speed is 42 MPH, and given the rain I"
                                          : "Your set speed is 42 MPH because the";
          CannedReply r =
              TextReply(nlohmann::json({{"reply", reply}, {"proposal", nullptr}}).dump());
          if (says_length) {
            nlohmann::json body = nlohmann::json::parse(r.body);
            body["choices"][0]["finish_reason"] = "length";
            r.body = body.dump();
          }
          return r;
        });
    ChatTestServer server(std::ref(model));
    Harness h(server);
    TurnTrace t = h.Say("what is my set speed");
    EXPECT_EQ(Fallbacks(t, "responder"), 1) << says_length;
    EXPECT_TRUE(Has(t.notes.at(0), says_length ? "cut off" : "stops mid-sentence"))
        << t.notes.at(0);
  }
}

TEST(Adequacy, ReplyQuotingThePromptIsAnsweredOnBoard) {
  for (const char* quote :
       {"You are the voice of an in-car driver-assistance agent. Reply to the driver.",
        R"(Data: {"safe_speed_policy": {"max_recommendation_mph": 30}} so 42 MPH.)"}) {
    UselessModel model("responder", Says(quote));
    ChatTestServer server(std::ref(model));
    Harness h(server);
    TurnTrace t = h.Say("what is my set speed");
    EXPECT_EQ(Fallbacks(t, "responder"), 1) << quote;
    EXPECT_TRUE(Has(t.notes.at(0), "quotes the prompt")) << t.notes.at(0);
  }
  // Nor a parrot of the driver's words.
  UselessModel parrot("responder", Says("What is my set speed?"));
  ChatTestServer server(std::ref(parrot));
  Harness h(server);
  TurnTrace t = h.Say("what is my set speed");
  EXPECT_TRUE(Has(t.notes.at(0), "repeats what the driver said")) << t.notes.at(0);
}

TEST(Adequacy, ActuatorThatDoesNothingOnAConfirmationIsOverruled) {
  UselessModel model("actuator", [](const nlohmann::json&) -> std::optional<CannedReply> {
    return TextReply("Understood.");
  });
  ChatTestServer server(std::ref(model));
  Harness h(server);
  h.Say(kAsk, RainScene());
  TurnTrace yes = h.Say("yes");
  EXPECT_EQ(Fallbacks(yes, "actuator"), 1);
  ASSERT_TRUE(yes.command && yes.command->ok) << yes.response;
  EXPECT_EQ(yes.command->call.arguments["speed"], 30);
  EXPECT_DOUBLE_EQ(h.vehicle.ReadTelemetry()->set_speed_mph.value_or(-1), 30);
}

TEST(Adequacy, AWellBehavedModelIsNeverOverruled) {
  // No false alarms: the scripted model answers every kind of turn usefully,
  // and every answer the driver hears is the model's.
  testing::ScriptedChatModel model;
  ChatTestServer server(std::ref(model));
  Harness h(server);
  for (const char* u : {kAsk, "yes", "what is my set speed", "how is the road ahead",
                        "keep more distance", "yes", "recommend a safe speed", "make it 25 instead",
                        "turn off lane keeping", "yes", "nah leave it"}) {
    TurnTrace t = h.Say(u, RainScene());
    EXPECT_FALSE(t.fell_back) << u << ": " << (t.notes.empty() ? "" : t.notes[0]);
  }
}

// The checks on their own, where a server is beside the point.
TEST(AdequacyChecks, AGrammarThatIsNotSureLeavesTheModelsReading) {
  RefinedQuery model, grammar;
  model.metadata.intent = Intent::kSetLaneKeeping;
  grammar.metadata.intent = Intent::kUnknown;
  EXPECT_TRUE(CheckRefinement(model, grammar).ok());
  grammar.metadata.intent = Intent::kQueryStatus;
  EXPECT_FALSE(CheckRefinement(model, grammar).ok());
}

TEST(AdequacyChecks, NumbersMaySoundAsWords) {
  RefinedQuery q;
  q.metadata.intent = Intent::kQueryStatus;
  q.metadata.slots.topic = "set_speed";
  TurnContext c;
  c.telemetry = DowntownTelemetry();
  Response model, local;
  model.text = "Your set speed is forty two miles per hour.";
  EXPECT_TRUE(CheckReplyDoesItsJob(q, c, model, local).ok());
  model.text = "Your set speed is forty miles per hour.";
  EXPECT_FALSE(CheckReplyDoesItsJob(q, c, model, local).ok());
}

}  // namespace
}  // namespace scadas
