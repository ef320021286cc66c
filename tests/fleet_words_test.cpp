// What the agent may say about other drivers' choices: an aggregate of at
// least k drivers, for these conditions, never faster than the policy.
#include "scadas/agent/fleet_words.hpp"

#include <gtest/gtest.h>

#include "test_fixtures.hpp"

namespace scadas {
namespace {

SceneFacts Fog() {
  SceneFacts s;
  s.road_type = RoadType::kHighway;
  s.weather = Weather::kFog;
  s.visibility_m = 80;
  s.light = Light::kDay;
  return s;
}

FleetPlaceSummary SevenDriversChoose30() {
  return testing::SevenDriversChoose30InFogAt("hw_north", 300);  // bucket 6
}

SpeedRecommendation Policy(double mph, Units units = Units::kImperial) {
  SpeedRecommendation r;
  r.speed_mph = mph;
  r.units = units;
  return r;
}

TEST(FleetWordsTest, QuotesTheFleetsUsualChoiceInTheseConditions) {
  EXPECT_EQ(FleetWords(SevenDriversChoose30(), Fog(), Policy(35), kFleetMinDrivers),
            "Drivers here in fog usually choose 30 MPH.");
  SceneFacts night_rain = Fog();
  night_rain.weather = Weather::kRain;
  night_rain.light = Light::kNight;
  FleetPlaceSummary f = SevenDriversChoose30();
  f.weather = Weather::kRain;
  f.light = Light::kNight;
  EXPECT_EQ(FleetWords(f, night_rain, Policy(35, Units::kMetric), kFleetMinDrivers),
            "Drivers here in the rain at night usually choose 48 km/h.");
}

TEST(FleetWordsTest, SaysNothingBelowKDrivers) {
  FleetPlaceSummary f = SevenDriversChoose30();
  f.drivers = kFleetMinDrivers - 1;
  EXPECT_EQ(FleetWords(f, Fog(), Policy(35), kFleetMinDrivers), "");
  f.drivers = kFleetMinDrivers;
  EXPECT_NE(FleetWords(f, Fog(), Policy(35), kFleetMinDrivers), "");
}

TEST(FleetWordsTest, NeverQuotesAChoiceFasterThanThePolicy) {
  FleetPlaceSummary f = SevenDriversChoose30();
  f.median_mph = 45;  // the fleet drives faster than this fog allows
  EXPECT_EQ(FleetWords(f, Fog(), Policy(35), kFleetMinDrivers), "");
  f.median_mph = 35;  // equal is not faster
  EXPECT_EQ(FleetWords(f, Fog(), Policy(35), kFleetMinDrivers),
            "Drivers here in fog usually choose 35 MPH.");
}

TEST(FleetWordsTest, OtherConditionsAreNotThese) {
  SceneFacts clear = Fog();
  clear.weather = Weather::kClear;
  EXPECT_EQ(FleetWords(SevenDriversChoose30(), clear, Policy(35), kFleetMinDrivers), "");
  SceneFacts night = Fog();
  night.light = Light::kNight;
  EXPECT_EQ(FleetWords(SevenDriversChoose30(), night, Policy(35), kFleetMinDrivers), "");
}

}  // namespace
}  // namespace scadas
