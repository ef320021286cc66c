// The Clock seam: a TestClock moves only when the test moves it, and what
// the agent times is timed on the clock it was given.
#include "scadas/core/clock.hpp"

#include <gtest/gtest.h>

#include "scadas/agent/agent.hpp"
#include "scadas/backends/local/local_modules.hpp"
#include "scadas/sim/virtual_vehicle.hpp"
#include "test_fixtures.hpp"

namespace scadas {
namespace {

TEST(ClockTest, StopwatchOnATestClockMeasuresOnlyWhatTheTestAdvanced) {
  TestClock clock(100);
  Stopwatch sw(clock);
  EXPECT_EQ(sw.ms(), 0);
  clock.Advance(1.5);
  EXPECT_DOUBLE_EQ(sw.seconds(), 1.5);
  EXPECT_DOUBLE_EQ(sw.ms(), 1500);
  sw.Restart();
  EXPECT_EQ(sw.ms(), 0);
  EXPECT_DOUBLE_EQ(clock.MonoSeconds(), 101.5);
}

TEST(ClockTest, TestClockWallReadingMovesWithTheMonotonicOne) {
  TestClock clock(0, 1000);
  clock.Advance(10);
  EXPECT_DOUBLE_EQ(clock.WallSeconds(), 1010);
}

TEST(ClockTest, RealClockIsMonotonic) {
  const double a = Clock::Real().MonoSeconds();
  EXPECT_GE(Clock::Real().MonoSeconds(), a);
  EXPECT_GT(Clock::Real().WallSeconds(), 1.7e9);  // after 2023
}

TEST(ClockTest, AgentTimesItsModulesOnTheClockItWasGiven) {
  TestClock clock;
  VirtualVehicle vehicle(testing::DowntownTelemetry());
  AgentOptions o;
  o.clock = &clock;
  Agent agent(MakeLocalModules(), &vehicle, nullptr, o);
  TurnTrace t = agent.RunTurn({"recommend a safe speed", testing::RainScene(), std::nullopt});
  ASSERT_TRUE(t.modules.count("refiner"));
  EXPECT_EQ(t.modules["refiner"].ms, 0);  // the clock stood still
  EXPECT_EQ(t.modules["responder"].ms, 0);
}

}  // namespace
}  // namespace scadas
