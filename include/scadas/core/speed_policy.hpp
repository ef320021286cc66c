// The speed policy: a physics-grounded safe speed for the scene.
//
// Recommend the highest speed, rounded down to a 5 MPH step (5 km/h for a
// metric driver), that is at most the posted limit and whose AASHTO stopping
// sight distance fits inside the estimated visibility:
//   SSD(ft) = 1.47 * V * t + 1.075 * V^2 / a     (V mph, t s, a ft/s^2)
// with each surface's deceleration (road_conditions.hpp's table). Rain and fog both wet the road,
// so fog is never faster than rain: on the same road a condition at least as wet with no more
// visibility never gets a higher speed (docs/speed-policy.md; speed_policy_test pins it over a
// grid). The local backend recommends with it; for the LLM backend it bounds what a model may
// propose.
#pragma once

#include <optional>
#include <string>

#include "scadas/core/scene.hpp"
#include "scadas/core/units.hpp"

namespace scadas {

struct SpeedPolicyParams {
  double reaction_s = 2.5;  // AASHTO design perception-reaction time
  // Each weather's deceleration and cap on the limit: its row in
  // road_conditions.cpp (AASHTO dry 11.2 ft/s^2, wet 8.4, wet roads capped at
  // two thirds of the limit as drivers' manuals advise).
  double heavy_traffic_reduction_mph = 5;
  double pedestrian_reduction_mph = 5;  // pedestrians in view on an urban road
  // Low-beam headlights light about 100 m: at night that bounds visibility.
  double night_visibility_cap_m = 100;
  // Recommendations are whole steps of the driver's unit (never below one
  // step), carried in mph exactly: 70 km/h is 43.4959... mph, not 43 or 44.
  Units units = Units::kImperial;
  double step = 5;  // in `units`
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
  double speed_mph = 0;  // a whole step of `units`, in mph (exact, not rounded)
  Units units = Units::kImperial;
  double step = 5;  // in `units`
  SpeedLimiter limiter = SpeedLimiter::kPostedLimit;
  // The constraint the traffic and pedestrian reductions were taken from
  // (the same as `limiter` when neither applied).
  SpeedLimiter base_limiter = SpeedLimiter::kPostedLimit;
  bool traffic_reduced = false;
  bool pedestrians_reduced = false;
  double posted_limit_mph = 0;
  std::optional<double> visibility_m;     // the visibility the policy used
  std::optional<double> sight_limit_mph;  // highest speed the SSD allows (unrounded)
  double decel_ftps2 = 0;
  bool wet = false;  // a slippery surface (rain or fog: a wet road)
};

// True for the weathers that leave the road slippery (rain, and fog: its
// droplets settle); the table's rows with a surface.
bool WetsTheRoad(Weather w);

// One spoken clause saying why, e.g. "fog limits visibility to about 60 m and
// wets the road, and at that speed you can stop within what you can see".
// When the speed is below the limit for rounding alone it says so ("rounded
// down to 40 MPH, speeds go in 5 MPH steps"), so a reply never calls the limit
// safe while proposing something else without saying why.
std::string SpeedReason(const SpeedRecommendation& r, const SceneFacts& scene, Units units);

double StoppingSightDistanceFt(double speed_mph, double reaction_s, double decel_ftps2);
// The highest speed (mph, unrounded) whose SSD fits in the distance.
double MaxSpeedForSightDistance(double distance_m, double reaction_s, double decel_ftps2);

// The posted limit from telemetry, or a default for the road type when the
// limit is unknown (65 highway, 30 urban).
double PostedLimitMph(const Telemetry& t, const SceneFacts& s);

SpeedRecommendation RecommendSpeed(const SceneFacts& scene, const Telemetry& telemetry,
                                   const SpeedPolicyParams& params = {});

// What a revisit offers again: the driver's own choice at this place and in
// these conditions, but never more than the agent recommended there when they
// chose it (`recommended_then_mph`; the policy's value now when that is not
// stored). The agent keeps its answers the same on every lap and never
// proposes faster than its own policy did; a driver who wants more says so
// again and the guard's hard bounds still apply (docs/speed-policy.md).
// Both stored values are read whole in the driver's unit (a choice made in
// the other unit reads whole), so every backend offers the same value.
double RevisitOfferMph(double chosen_mph, std::optional<double> recommended_then_mph,
                       double policy_now_mph, Units units);

}  // namespace scadas
