// The speed policy: AASHTO stopping sight distance against visibility, wet
// roads, traffic, night; the paper's 2x3 matrix.
#include "scadas/core/speed_policy.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <sstream>
#include <vector>

#include "scadas/core/road_conditions.hpp"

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
  double expected_mph;
};

TEST(SpeedPolicy, PaperMatrixIsDifferentiatedAndOrdered) {
  // Realistic visibilities: clear 1000 m, moderate rain 300 m, fog 60 m on the
  // highway and 40 m downtown.
  const Cell cells[] = {
      {RoadType::kHighway, 65, Weather::kClear, 1000, 65},
      {RoadType::kHighway, 65, Weather::kRain, 300, 40},
      {RoadType::kHighway, 65, Weather::kFog, 60, 25},  // fog wets the road too
      {RoadType::kUrban, 35, Weather::kClear, 1000, 35},
      {RoadType::kUrban, 35, Weather::kRain, 300, 20},
      {RoadType::kUrban, 35, Weather::kFog, 40, 20},
  };
  for (const Cell& c : cells) {
    SCOPED_TRACE(std::string(ToString(c.road)) + " " + std::string(ToString(c.weather)));
    auto r = RecommendSpeed(Scene(c.road, c.weather, c.visibility_m), Road(c.limit, c.road));
    EXPECT_EQ(r.speed_mph, c.expected_mph);
    EXPECT_EQ(std::fmod(r.speed_mph, 5), 0);
    EXPECT_LE(r.speed_mph, c.limit);
  }
  for (auto [road, limit, fog_vis] :
       {std::tuple{RoadType::kHighway, 65.0, 60.0}, std::tuple{RoadType::kUrban, 35.0, 40.0}}) {
    double clear = RecommendSpeed(Scene(road, Weather::kClear, 1000), Road(limit, road)).speed_mph;
    double rain = RecommendSpeed(Scene(road, Weather::kRain, 300), Road(limit, road)).speed_mph;
    double fog = RecommendSpeed(Scene(road, Weather::kFog, fog_vis), Road(limit, road)).speed_mph;
    EXPECT_GT(clear, rain);
    EXPECT_GE(rain, fog);
  }
}

TEST(SpeedPolicy, RecommendedSpeedStopsWithinVisibility) {
  for (double vis = 20; vis <= 400; vis += 7) {
    auto r =
        RecommendSpeed(Scene(RoadType::kHighway, Weather::kFog, vis), Road(65, RoadType::kHighway));
    ASSERT_TRUE(r.wet) << "fog wets the road";
    EXPECT_EQ(r.decel_ftps2, 8.4);
    if (r.speed_mph > 5) {
      EXPECT_LE(StoppingSightDistanceFt(r.speed_mph, 2.5, 8.4), vis * 3.28084 + 1e-6) << vis;
      // ...and is the highest 5 mph step that does, under the wet-road cap.
      if (r.speed_mph + 5 <= 65 * 2.0 / 3.0) {
        EXPECT_GT(StoppingSightDistanceFt(r.speed_mph + 5, 2.5, 8.4), vis * 3.28084) << vis;
      }
    }
  }
}

TEST(SpeedPolicy, DenserFogNeverRecommendsFaster) {
  double previous = 1000;
  for (double vis = 400; vis >= 10; vis -= 5) {
    double v =
        RecommendSpeed(Scene(RoadType::kHighway, Weather::kFog, vis), Road(65, RoadType::kHighway))
            .speed_mph;
    EXPECT_LE(v, previous) << vis;
    previous = v;
  }
}

TEST(SpeedPolicy, HeavyTrafficNightAndPedestriansSlowDown) {
  Telemetry hw = Road(65, RoadType::kHighway);
  double light =
      RecommendSpeed(Scene(RoadType::kHighway, Weather::kClear, 1000, Traffic::kLight), hw)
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
  EXPECT_NE(SpeedReason(wet, rain, Units::kMetric).find("65 MPH (104.6 km/h)"), std::string::npos);
}

// The speed limits a driver meets: mph-posted roads, and km/h-posted ones as
// the SUMO bridge reads them (m/s to mph, rounded to 0.1 mph).
std::vector<double> GridLimitsMph() {
  std::vector<double> out = {15, 20, 25, 30, 35, 40, 45, 50, 55, 60, 65, 70, 75};
  for (double kmh : {20, 30, 40, 50, 60, 70, 80, 90, 100, 110, 120, 130}) {
    out.push_back(std::round(kmh / kKmhPerMph * 10) / 10);
  }
  return out;
}

// b's surface is at least as slippery as a's: no more friction and no
// looser cap (clear < rain = fog < snow), read from the table.
bool AtLeastAsSlippery(Weather b, Weather a) {
  const WeatherRow &rb = *FindWeather(b), &ra = *FindWeather(a);
  return rb.decel_ftps2 <= ra.decel_ftps2 && rb.limit_fraction <= ra.limit_fraction;
}

// Issue 15 item 5: downtown (35 mph), fog with 60 m of visibility was
// recommended 30 mph and rain with 400 m 20: fog read as safer than drizzle.
// A snow-covered road: packed snow's friction (0.2 g) and half the limit
// (the CDL manual: "reduce speed by a half, or more"), said as such.
TEST(SpeedPolicy, ASnowCoveredRoadGetsHalfTheLimitAndSaysWhy) {
  Telemetry highway = Road(65, RoadType::kHighway);
  auto snow = RecommendSpeed(Scene(RoadType::kHighway, Weather::kSnow, 1000), highway);
  auto rain = RecommendSpeed(Scene(RoadType::kHighway, Weather::kRain, 1000), highway);
  EXPECT_TRUE(snow.wet);
  EXPECT_EQ(snow.decel_ftps2, 6.4);
  EXPECT_EQ(snow.speed_mph, 30);  // 65 / 2 = 32.5, down to a 5 step
  EXPECT_EQ(rain.speed_mph, 40);  // two thirds
  EXPECT_EQ(SpeedReason(snow, Scene(RoadType::kHighway, Weather::kSnow, 1000), Units::kImperial),
            "snow covers the road, and braking takes longer, so I keep at least half below the 65 "
            "MPH limit");
  // With 100 m of visibility the sight distance binds, and on snow it is
  // longer: 34.6 mph against 38.3 on a wet road, 30 against 35 in steps.
  auto snow_near = RecommendSpeed(Scene(RoadType::kHighway, Weather::kSnow, 100), highway);
  auto rain_near = RecommendSpeed(Scene(RoadType::kHighway, Weather::kRain, 100), highway);
  EXPECT_EQ(snow_near.speed_mph, 30);
  EXPECT_EQ(rain_near.speed_mph, 35);
}

TEST(SpeedPolicy, FogIsNeverFasterThanRainWithMoreVisibility) {
  Telemetry downtown = Road(35, RoadType::kUrban);
  auto fog = RecommendSpeed(Scene(RoadType::kUrban, Weather::kFog, 60), downtown);
  auto rain = RecommendSpeed(Scene(RoadType::kUrban, Weather::kRain, 400), downtown);
  EXPECT_LE(fog.speed_mph, rain.speed_mph);
  EXPECT_TRUE(fog.wet);
  std::string why = SpeedReason(fog, Scene(RoadType::kUrban, Weather::kFog, 60), Units::kImperial);
  EXPECT_NE(why.find("fog"), std::string::npos) << why;
  EXPECT_NE(why.find("wet"), std::string::npos) << why;
}

// The ordering rule over a grid: on the same road (limit, road type, light,
// traffic, pedestrians, units), a condition at least as wet with no more
// visibility never gets a higher speed; and every speed is a whole step of
// the driver's unit, at most the limit.
TEST(SpeedPolicy, LowerVisibilityOrWetterNeverGivesAHigherSpeedOverAGrid) {
  std::vector<Weather> weathers;
  for (const WeatherRow& r : WeatherTable()) weathers.push_back(r.weather);
  const double visibilities[] = {5,   10,  20,  30,  40,  50,  60,  80,   100,  120,
                                 150, 200, 250, 300, 400, 600, 800, 1000, 2000, 5000};
  int checked = 0, failures = 0;
  std::ostringstream first;
  for (Units units : {Units::kImperial, Units::kMetric}) {
    SpeedPolicyParams p;
    p.units = units;
    for (double limit : GridLimitsMph()) {
      for (RoadType road : {RoadType::kUrban, RoadType::kHighway}) {
        for (Light light : {Light::kDay, Light::kNight}) {
          for (Traffic traffic : {Traffic::kLight, Traffic::kHeavy}) {
            for (int pedestrians : {0, 3}) {
              struct Point {
                Weather w;
                double vis;
                double mph;
              };
              std::vector<Point> pts;
              for (Weather w : weathers) {
                for (double vis : visibilities) {
                  SceneFacts s = Scene(road, w, vis, traffic);
                  s.light = light;
                  s.pedestrians = pedestrians;
                  double mph = RecommendSpeed(s, Road(limit, road), p).speed_mph;
                  double shown = InUnits(mph, units);
                  EXPECT_NEAR(shown, std::round(shown / 5) * 5, 1e-9) << "not a 5-step";
                  EXPECT_LE(shown, InUnits(limit, units) + 0.1);  // the limit, as posted
                  pts.push_back({w, vis, mph});
                }
              }
              for (const Point& a : pts) {
                for (const Point& b : pts) {
                  // b is at least as severe as a: as wet or wetter, no more visibility.
                  if (!AtLeastAsSlippery(b.w, a.w) || b.vis > a.vis) continue;
                  ++checked;
                  if (b.mph <= a.mph + 1e-9) continue;
                  if (failures++ < 5) {
                    first << ToString(b.w) << " " << b.vis << " m gives " << InUnits(b.mph, units)
                          << " but " << ToString(a.w) << " " << a.vis << " m gives "
                          << InUnits(a.mph, units) << " (limit " << limit << " mph, "
                          << UnitName(units) << ", " << ToString(road) << ", " << ToString(light)
                          << ", traffic " << ToString(traffic) << ")\n";
                  }
                }
              }
            }
          }
        }
      }
    }
  }
  EXPECT_EQ(failures, 0) << first.str();
  EXPECT_GT(checked, 500'000);
}

TEST(SpeedPolicy, MetricDriversGetWholeFiveKmhStepsCarriedExactly) {
  // A 70 km/h road as SUMO's bridge reads it: 43.5 mph.
  Telemetry foreign = Road(std::round(70 / kKmhPerMph * 10) / 10, RoadType::kHighway);
  SceneFacts clear = Scene(RoadType::kHighway, Weather::kClear, 1000);
  SpeedPolicyParams metric;
  metric.units = Units::kMetric;
  auto r = RecommendSpeed(clear, foreign, metric);
  EXPECT_DOUBLE_EQ(r.speed_mph, 70 / kKmhPerMph);  // 70 km/h exactly, not 40 mph = 64 km/h
  EXPECT_EQ(FormatSpeed(r.speed_mph, Units::kMetric), "70 km/h");
  EXPECT_EQ(SpeedReason(r, clear, Units::kMetric),
            "conditions look good with visibility about 1000 m, so the posted limit of 70 km/h "
            "is safe");
  // An imperial driver on that road gets 40 MPH, and is told why it is not the limit.
  auto imperial = RecommendSpeed(clear, foreign);
  EXPECT_EQ(imperial.speed_mph, 40);
  EXPECT_EQ(SpeedReason(imperial, clear, Units::kImperial),
            "conditions look good with visibility about 1000 m, so I go by the posted limit of "
            "70 km/h (43.5 MPH), rounded down to 40 MPH (speeds go in 5 MPH steps)");
  // 30 km/h arrives as 18.6 mph (29.93 km/h) and is still a 30 km/h road.
  auto slow = RecommendSpeed(clear, Road(18.6, RoadType::kUrban), metric);
  EXPECT_EQ(FormatSpeed(slow.speed_mph, Units::kMetric), "30 km/h");
}

}  // namespace
}  // namespace scadas
