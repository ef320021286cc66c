// The speed policy: AASHTO stopping sight distance against visibility, wet
// roads, traffic, night; the paper's 2x3 matrix.
#include "scadas/speed_policy.hpp"

#include <gtest/gtest.h>

namespace scadas {
namespace {

Telemetry Road(double limit, RoadType type) {
  Telemetry t;
  t.speed_limit_mph = limit;
  t.road_type = type;
  return t;
}

SceneFacts Scene(RoadType road, Weather w, double visibility_m,
                 Traffic traffic = Traffic::kModerate) {
  SceneFacts s;
  s.road_type = road;
  s.weather = w;
  s.visibility_m = visibility_m;
  s.traffic = traffic;
  s.light = Light::kDay;
  return s;
}

TEST(StoppingSightDistance, MatchesTheAashtoFormula) {
  // 60 mph: 1.47*60*2.5 + 1.075*3600/11.2 = 220.5 + 345.5 = 566 ft (Green Book: 570 ft).
  EXPECT_NEAR(StoppingSightDistanceFt(60, 2.5, 11.2), 566.0, 0.5);
  // The inverse gives back the speed.
  double ft = StoppingSightDistanceFt(42, 2.5, 11.2);
  EXPECT_NEAR(MaxSpeedForSightDistance(ft / 3.28084, 2.5, 11.2), 42, 1e-6);
}

struct Cell {
  RoadType road;
  double limit;
  Weather weather;
  double visibility_m;
  int expected_mph;
};

TEST(SpeedPolicy, PaperMatrixIsDifferentiatedAndOrdered) {
  // Realistic visibilities: clear 1000 m, moderate rain 300 m, fog 60 m on the
  // highway and 40 m downtown.
  const Cell cells[] = {
      {RoadType::kHighway, 65, Weather::kClear, 1000, 65},
      {RoadType::kHighway, 65, Weather::kRain, 300, 40},
      {RoadType::kHighway, 65, Weather::kFog, 60, 30},
      {RoadType::kUrban, 35, Weather::kClear, 1000, 35},
      {RoadType::kUrban, 35, Weather::kRain, 300, 20},
      {RoadType::kUrban, 35, Weather::kFog, 40, 20},
  };
  for (const Cell& c : cells) {
    SCOPED_TRACE(std::string(ToString(c.road)) + " " + std::string(ToString(c.weather)));
    auto r = RecommendSpeed(Scene(c.road, c.weather, c.visibility_m), Road(c.limit, c.road));
    EXPECT_EQ(r.speed_mph, c.expected_mph);
    EXPECT_EQ(r.speed_mph % 5, 0);
    EXPECT_LE(r.speed_mph, c.limit);
  }
  for (auto [road, limit, fog_vis] :
       {std::tuple{RoadType::kHighway, 65.0, 60.0}, std::tuple{RoadType::kUrban, 35.0, 40.0}}) {
    int clear = RecommendSpeed(Scene(road, Weather::kClear, 1000), Road(limit, road)).speed_mph;
    int rain = RecommendSpeed(Scene(road, Weather::kRain, 300), Road(limit, road)).speed_mph;
    int fog = RecommendSpeed(Scene(road, Weather::kFog, fog_vis), Road(limit, road)).speed_mph;
    EXPECT_GT(clear, rain);
    EXPECT_GE(rain, fog);
  }
}

TEST(SpeedPolicy, RecommendedSpeedStopsWithinVisibility) {
  for (double vis = 20; vis <= 400; vis += 7) {
    auto r =
        RecommendSpeed(Scene(RoadType::kHighway, Weather::kFog, vis), Road(65, RoadType::kHighway));
    if (r.speed_mph > 5) {
      EXPECT_LE(StoppingSightDistanceFt(r.speed_mph, 2.5, 11.2), vis * 3.28084 + 1e-6) << vis;
      // ...and is the highest 5 mph step that does.
      if (r.speed_mph < 65) {
        EXPECT_GT(StoppingSightDistanceFt(r.speed_mph + 5, 2.5, 11.2), vis * 3.28084) << vis;
      }
    }
  }
}

TEST(SpeedPolicy, DenserFogNeverRecommendsFaster) {
  int previous = 1000;
  for (double vis = 400; vis >= 10; vis -= 5) {
    int v =
        RecommendSpeed(Scene(RoadType::kHighway, Weather::kFog, vis), Road(65, RoadType::kHighway))
            .speed_mph;
    EXPECT_LE(v, previous) << vis;
    previous = v;
  }
}

TEST(SpeedPolicy, HeavyTrafficNightAndPedestriansSlowDown) {
  Telemetry hw = Road(65, RoadType::kHighway);
  int light = RecommendSpeed(Scene(RoadType::kHighway, Weather::kClear, 1000, Traffic::kLight), hw)
                  .speed_mph;
  auto heavy =
      RecommendSpeed(Scene(RoadType::kHighway, Weather::kClear, 1000, Traffic::kHeavy), hw);
  EXPECT_EQ(light, 65);
  EXPECT_EQ(heavy.speed_mph, 60);
  EXPECT_EQ(heavy.limiter, SpeedLimiter::kTraffic);

  SceneFacts night = Scene(RoadType::kHighway, Weather::kClear, 1000);
  night.light = Light::kNight;
  auto n = RecommendSpeed(night, hw);
  EXPECT_EQ(n.limiter, SpeedLimiter::kNight);
  EXPECT_LT(n.speed_mph, 65);

  SceneFacts ped = Scene(RoadType::kUrban, Weather::kClear, 1000);
  ped.pedestrians = 2;
  EXPECT_EQ(RecommendSpeed(ped, Road(35, RoadType::kUrban)).speed_mph, 30);
}

TEST(SpeedPolicy, NoSceneFallsBackToThePostedLimitAndSaysSo) {
  auto r = RecommendSpeed(SceneFacts{}, Road(45, RoadType::kUrban));
  EXPECT_EQ(r.speed_mph, 45);
  EXPECT_EQ(r.limiter, SpeedLimiter::kNoScene);
  EXPECT_NE(SpeedReason(r, SceneFacts{}, Units::kImperial).find("can't see"), std::string::npos);
}

TEST(SpeedPolicy, ReasonNamesTheBindingConstraintInTheDriversUnits) {
  SceneFacts fog = Scene(RoadType::kHighway, Weather::kFog, 60);
  auto r = RecommendSpeed(fog, Road(65, RoadType::kHighway));
  std::string why = SpeedReason(r, fog, Units::kImperial);
  EXPECT_NE(why.find("fog"), std::string::npos);
  EXPECT_NE(why.find("60 m"), std::string::npos);
  SceneFacts rain = Scene(RoadType::kHighway, Weather::kRain, 300);
  auto wet = RecommendSpeed(rain, Road(65, RoadType::kHighway));
  EXPECT_NE(SpeedReason(wet, rain, Units::kMetric).find("105 km/h"), std::string::npos);
}

}  // namespace
}  // namespace scadas
