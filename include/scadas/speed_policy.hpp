// The speed policy: a physics-grounded safe speed for the scene.
//
// Recommend the highest speed, rounded down to 5 mph, that is at most the
// posted limit and whose AASHTO stopping sight distance fits inside the
// estimated visibility:
//   SSD(ft) = 1.47 * V * t + 1.075 * V^2 / a     (V mph, t s, a ft/s^2)
// with lower deceleration on a wet road. The local backend recommends with it;
// for the LLM backend it bounds what a model may propose.
#pragma once

#include <optional>
#include <string>

#include "scadas/scene.hpp"
#include "scadas/units.hpp"

namespace scadas {

struct SpeedPolicyParams {
  double reaction_s = 2.5;        // AASHTO design perception-reaction time
  double decel_dry_ftps2 = 11.2;  // AASHTO design deceleration
  double decel_wet_ftps2 = 8.4;   // rain: friction down by about a quarter
  // Drivers' manuals (e.g. the US CDL manual) say to cut speed by about a third
  // on wet roads; the policy caps rain at this fraction of the posted limit.
  double wet_limit_fraction = 2.0 / 3.0;
  double heavy_traffic_reduction_mph = 5;
  double pedestrian_reduction_mph = 5;  // pedestrians in view on an urban road
  // Low-beam headlights light about 100 m: at night that bounds visibility.
  double night_visibility_cap_m = 100;
  double step_mph = 5;
  double min_speed_mph = 5;
};

// Why the recommended speed is what it is; the first binding constraint.
enum class SpeedLimiter {
  kPostedLimit,
  kVisibility,
  kWetRoad,
  kTraffic,
  kPedestrians,
  kNight,
  kDriverPreference,
  kNoScene
};

struct SpeedRecommendation {
  int speed_mph = 0;
  SpeedLimiter limiter = SpeedLimiter::kPostedLimit;
  double posted_limit_mph = 0;
  std::optional<double> visibility_m;     // the visibility the policy used
  std::optional<double> sight_limit_mph;  // highest speed the SSD allows (unrounded)
  double decel_ftps2 = 0;
  bool wet = false;
};

// One spoken clause saying why, e.g. "fog limits visibility to about 60 m, and
// at that speed you can stop within what you can see".
std::string SpeedReason(const SpeedRecommendation& r, const SceneFacts& scene, Units units);

double StoppingSightDistanceFt(double speed_mph, double reaction_s, double decel_ftps2);
// The highest speed (mph, unrounded) whose SSD fits in the distance.
double MaxSpeedForSightDistance(double distance_m, double reaction_s, double decel_ftps2);

// The posted limit from telemetry, or a default for the road type when the
// limit is unknown (65 highway, 30 urban).
double PostedLimitMph(const Telemetry& t, const SceneFacts& s);

SpeedRecommendation RecommendSpeed(const SceneFacts& scene, const Telemetry& telemetry,
                                   const SpeedPolicyParams& params = {});

}  // namespace scadas
