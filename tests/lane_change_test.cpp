// A lane change, the first function added as a row of the ADAS table: asked
// for, proposed, confirmed and applied on the virtual car; refused where there
// is no lane on that side; checked by the guard like every other call.
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include "scadas/agent/agent.hpp"
#include "scadas/backends/local/local_modules.hpp"
#include "scadas/core/adas_functions.hpp"
#include "scadas/sim/virtual_vehicle.hpp"
#include "test_fixtures.hpp"

namespace scadas {
namespace {

// A three-lane highway, the car in the middle lane.
Telemetry Highway(int lane) {
  Telemetry t = *PresetTelemetry("highway");
  t.lane = lane;
  t.lanes = 3;
  return t;
}

FunctionCall ChangeLane(const std::string& direction) {
  return {"change_lane", {{"direction", direction}}};
}

TEST(LaneChange, AskedThenConfirmedMovesTheCarOneLaneLeft) {
  VirtualVehicle car(Highway(1));
  Agent agent(MakeLocalModules(), &car, nullptr);
  TurnTrace ask = agent.RunTurn({"move to the left lane", std::nullopt, std::nullopt});
  EXPECT_EQ(ask.response, "I'll move to the left lane. Shall I go ahead?");
  ASSERT_TRUE(ask.proposal.has_value());
  EXPECT_EQ(*ask.proposal, ChangeLane("left"));
  EXPECT_EQ(car.ReadTelemetry()->lane, 1);  // nothing moves before the driver says yes

  TurnTrace yes = agent.RunTurn({"yes", std::nullopt, std::nullopt});
  EXPECT_EQ(yes.response, "Moving to the left lane.");
  EXPECT_EQ(car.ReadTelemetry()->lane, 2);
}

TEST(LaneChange, CloseParaphrasesAskForTheSameChange) {
  for (const auto& [said, direction] : std::vector<std::pair<std::string, std::string>>{
           {"change to the right lane", "right"},
           {"switch to the left lane please", "left"},
           {"can you move over to the right lane", "right"},
           {"get me into the left lane", "left"},
           {"change lanes to the left", "left"}}) {
    VirtualVehicle car(Highway(1));
    Agent agent(MakeLocalModules(), &car, nullptr);
    TurnTrace ask = agent.RunTurn({said, std::nullopt, std::nullopt});
    ASSERT_TRUE(ask.proposal.has_value()) << said << ": " << ask.response;
    EXPECT_EQ(*ask.proposal, ChangeLane(direction)) << said;
    EXPECT_EQ(ask.response, "I'll move to the " + direction + " lane. Shall I go ahead?");
  }
}

TEST(LaneChange, NoLaneOnThatSideIsRefusedWithTheReasonAndNothingWaits) {
  VirtualVehicle leftmost(Highway(2));
  Agent left(MakeLocalModules(), &leftmost, nullptr);
  TurnTrace l = left.RunTurn({"move to the left lane", std::nullopt, std::nullopt});
  EXPECT_EQ(l.response, "I can't do that: there is no lane to your left.");
  EXPECT_FALSE(l.proposal.has_value());
  left.RunTurn({"yes", std::nullopt, std::nullopt});
  EXPECT_EQ(leftmost.ReadTelemetry()->lane, 2);

  VirtualVehicle rightmost(Highway(0));
  Agent right(MakeLocalModules(), &rightmost, nullptr);
  EXPECT_EQ(right.RunTurn({"change to the right lane", std::nullopt, std::nullopt}).response,
            "I can't do that: there is no lane to your right.");
}

TEST(LaneChange, WithoutASideTheCarAsksWhichLane) {
  VirtualVehicle car(Highway(1));
  Agent agent(MakeLocalModules(), &car, nullptr);
  TurnTrace t = agent.RunTurn({"change lanes", std::nullopt, std::nullopt});
  EXPECT_EQ(t.response, "Which lane do you want, the one on your left or the one on your right?");
  EXPECT_FALSE(t.proposal.has_value());
}

TEST(LaneChange, TheGuardChecksTheSchemaAndTheRoad) {
  EXPECT_TRUE(ValidateFunctionCall(ChangeLane("left"), Highway(1)).ok());
  EXPECT_EQ(ValidateFunctionCall(ChangeLane("up"), Highway(1)).code(),
            Status::Code::kInvalidArgument);
  EXPECT_EQ(ValidateFunctionCall({"change_lane", {{"direction", "left"}, {"lane", 2}}}, Highway(1))
                .code(),
            Status::Code::kInvalidArgument);
  EXPECT_EQ(ValidateFunctionCall(ChangeLane("left"), Highway(2)).message(),
            "there is no lane to your left");
  EXPECT_EQ(ValidateFunctionCall(ChangeLane("right"), Highway(0)).message(),
            "there is no lane to your right");
  // Where the lane count is unknown only the rightmost lane is known to be the last.
  Telemetry unknown = Highway(5);
  unknown.lanes.reset();
  EXPECT_TRUE(ValidateFunctionCall(ChangeLane("left"), unknown).ok());
}

TEST(LaneChange, ThePageAndAnOldReplayLineReadAsBefore) {
  EXPECT_EQ(PageQuestion(ChangeLane("right"), Units::kImperial), "Move to the right lane?");
  // A replay line written before lane counts existed still parses; the count stays unknown.
  Telemetry t;
  ASSERT_TRUE(TelemetryFromJson(nlohmann::json{{"speed_mph", 50}, {"lane", 1}}, &t).ok());
  EXPECT_FALSE(t.lanes.has_value());
  ASSERT_TRUE(TelemetryFromJson(nlohmann::json{{"lanes", 3}}, &t).ok());
  EXPECT_EQ(t.lanes, 3);
  EXPECT_EQ(nlohmann::json(t)["lanes"], 3);
}

}  // namespace
}  // namespace scadas
