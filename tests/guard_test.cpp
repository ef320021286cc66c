// The function-call guard: tool schema and road bounds, for any producer.
#include <gtest/gtest.h>

#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "scadas/core/adas_functions.hpp"
#include "scadas/core/function_call.hpp"
#include "scadas/core/realdata.hpp"

namespace scadas {
namespace {

Telemetry Limit(double mph) {
  Telemetry t;
  t.speed_limit_mph = mph;
  return t;
}

FunctionCall Call(const std::string& text) {
  auto c = FunctionCallFromJson(nlohmann::json::parse(text));
  EXPECT_TRUE(c.ok()) << c.status().ToString();
  return c.ok() ? *c : FunctionCall{};
}

TEST(ToolSchemas, EmbeddedSchemasMatchPromptsToolsJson) {
  std::ifstream in(std::string(SCADAS_SOURCE_DIR) + "/prompts/tools.json");
  ASSERT_TRUE(in);
  std::stringstream ss;
  ss << in.rdbuf();
  EXPECT_EQ(AdasToolSchemas(), nlohmann::json::parse(ss.str()));
  ASSERT_EQ(AdasToolSchemas().size(), AdasFunctions().size());
}

// The prompts name the functions by hand: each must know every row of the table.
TEST(ToolSchemas, EveryPromptThatListsTheFunctionsNamesEachOne) {
  for (const char* file : {"refiner.txt", "schemas.json", "actuator.txt", "responder.txt"}) {
    std::ifstream in(std::string(SCADAS_SOURCE_DIR) + "/prompts/" + file);
    ASSERT_TRUE(in) << file;
    std::stringstream ss;
    ss << in.rdbuf();
    for (const AdasFunctionSpec& f : AdasFunctions()) {
      EXPECT_NE(ss.str().find(f.name), std::string::npos) << file << " does not name " << f.name;
    }
  }
}

TEST(Guard, AcceptsInBoundCalls) {
  EXPECT_TRUE(
      ValidateFunctionCall(Call(R"({"name":"set_speed","arguments":{"speed":40}})"), Limit(45))
          .ok());
  EXPECT_TRUE(
      ValidateFunctionCall(Call(R"({"name":"set_speed","arguments":{"speed":50}})"), Limit(45))
          .ok());
  EXPECT_TRUE(ValidateFunctionCall(
                  Call(R"({"name":"set_following_distance","arguments":{"gap":4}})"), Limit(45))
                  .ok());
  EXPECT_TRUE(ValidateFunctionCall(
                  Call(R"({"name":"set_lane_keeping","arguments":{"enabled":false}})"), Limit(45))
                  .ok());
}

TEST(Guard, SpeedAboveLimitPlusFiveIsOutOfRangeAndSaysTheBound) {
  Status s =
      ValidateFunctionCall(Call(R"({"name":"set_speed","arguments":{"speed":51}})"), Limit(45));
  EXPECT_EQ(s.code(), Status::Code::kOutOfRange);
  EXPECT_NE(s.message().find("50 MPH allowed"), std::string::npos) << s.message();
}

TEST(Guard, NeverAbove85EvenOnAFastRoad) {
  EXPECT_EQ(
      ValidateFunctionCall(Call(R"({"name":"set_speed","arguments":{"speed":86}})"), Limit(85))
          .code(),
      Status::Code::kOutOfRange);
  EXPECT_TRUE(
      ValidateFunctionCall(Call(R"({"name":"set_speed","arguments":{"speed":85}})"), Limit(85))
          .ok());
}

// A clear highway with traffic flowing at 63 under a 65 limit.
Telemetry FlowingHighway() {
  Telemetry t;
  t.speed_mph = 63;
  t.speed_limit_mph = 65;
  t.road_type = RoadType::kHighway;
  return t;
}

SceneFacts Clear(Weather w = Weather::kClear, Traffic traffic = Traffic::kLight) {
  SceneFacts s;
  s.road_type = RoadType::kHighway;
  s.weather = w;
  s.traffic = traffic;
  return s;
}

TEST(Guard, ASetSpeedFarBelowFlowingTrafficOnAClearHighwayIsRefusedAndSaysWhy) {
  Status s = ValidateInScene(Call(R"({"name":"set_speed","arguments":{"speed":10}})"),
                             FlowingHighway(), Clear());
  ASSERT_FALSE(s.ok());
  EXPECT_EQ(s.code(), Status::Code::kFailedPrecondition);
  EXPECT_NE(s.message().find("10 MPH is far below the 63 MPH"), std::string::npos) << s.message();
  EXPECT_NE(s.message().find("32 MPH or more"), std::string::npos) << s.message();
  // Unknown weather (no camera) is no reason to allow it either.
  EXPECT_FALSE(ValidateInScene(Call(R"({"name":"set_speed","arguments":{"speed":10}})"),
                               FlowingHighway(), SceneFacts{})
                   .ok());
}

TEST(Guard, TheFloorLeavesFogRainJamsTownAndModestSlowingAlone) {
  const FunctionCall ten = Call(R"({"name":"set_speed","arguments":{"speed":10}})");
  EXPECT_TRUE(ValidateInScene(ten, FlowingHighway(), Clear(Weather::kFog)).ok());
  EXPECT_TRUE(ValidateInScene(ten, FlowingHighway(), Clear(Weather::kRain)).ok());
  EXPECT_TRUE(ValidateInScene(ten, FlowingHighway(), Clear(Weather::kSnow)).ok());  // by its row
  EXPECT_TRUE(ValidateInScene(ten, FlowingHighway(), Clear(Weather::kClear, Traffic::kHeavy)).ok());
  Telemetry crawling = FlowingHighway();
  crawling.speed_mph = 15;  // already in a queue
  EXPECT_TRUE(ValidateInScene(ten, crawling, Clear()).ok());
  Telemetry town = FlowingHighway();
  town.road_type = RoadType::kUrban;
  SceneFacts town_scene = Clear();
  town_scene.road_type = RoadType::kUrban;
  EXPECT_TRUE(ValidateInScene(ten, town, town_scene).ok());
  EXPECT_TRUE(ValidateInScene(Call(R"({"name":"set_speed","arguments":{"speed":45}})"),
                              FlowingHighway(), Clear())
                  .ok());
}

TEST(Guard, RefusesSchemaViolations) {
  const char* bad[] = {
      R"({"name":"set_speed","arguments":{"speed":-5}})",
      R"({"name":"set_speed","arguments":{"speed":"forty"}})",
      R"({"name":"set_speed","arguments":{}})",
      R"({"name":"set_speed","arguments":{"speed":40,"force":true}})",
      R"({"name":"set_following_distance","arguments":{"gap":0}})",
      R"({"name":"set_following_distance","arguments":{"gap":5}})",
      R"({"name":"set_following_distance","arguments":{"gap":2.5}})",
      R"({"name":"set_lane_keeping","arguments":{"enabled":"no"}})",
      R"({"name":"open_doors","arguments":{}})",
      R"({"name":"get_current_weather","arguments":{"location":"Boston, MA"}})",
  };
  for (const char* text : bad) {
    EXPECT_FALSE(ValidateFunctionCall(Call(text), Limit(65)).ok()) << text;
  }
}

TEST(FunctionCallJson, ReadsOpenAiToolCallsWithStringArguments) {
  // A real Chat Completions tool_calls reply: arguments arrive as a JSON string.
  std::optional<std::filesystem::path> dir = RealDataDir();
  if (!dir) GTEST_SKIP() << kNoRealData;
  std::ifstream in(*dir / "openai" / "chat_functions_tool_calls.response.json");
  if (!in) GTEST_SKIP() << "no chat_functions_tool_calls.response.json in " << dir->string();
  nlohmann::json reply = nlohmann::json::parse(in);
  auto call = FunctionCallFromJson(reply["choices"][0]["message"]["tool_calls"][0]["function"]);
  ASSERT_TRUE(call.ok());
  EXPECT_EQ(call->name, "get_current_weather");
  EXPECT_EQ(call->arguments["location"], "Boston, MA");
  // ... and the guard refuses it: not an ADAS function.
  EXPECT_EQ(ValidateFunctionCall(*call, Limit(65)).code(), Status::Code::kInvalidArgument);
}

TEST(FunctionCallJson, MalformedCallsAreErrorsNotCrashes) {
  for (const char* text : {R"([])", R"({"arguments":{}})", R"({"name":7})",
                           R"({"name":"set_speed","arguments":"{not json"})",
                           R"({"name":"set_speed","arguments":"[1,2]"})"}) {
    EXPECT_FALSE(FunctionCallFromJson(nlohmann::json::parse(text)).ok()) << text;
  }
}

// The page's question says a speed as every reply does: "40 MPH", and a
// metric driver's whole km/h (the wire carries 70 km/h as 43.49... mph).
TEST(PageQuestion, SaysTheSpeedInTheRepliesUnitWords) {
  EXPECT_EQ(PageQuestion(SetSpeedCall(40), Units::kImperial), "Set speed to 40 MPH?");
  EXPECT_EQ(PageQuestion(SetSpeedCall(70 / kKmhPerMph), Units::kMetric), "Set speed to 70 km/h?");
}

}  // namespace
}  // namespace scadas
