#include "scadas/speed_policy.hpp"

#include <algorithm>
#include <cmath>

namespace scadas {
namespace {

constexpr double kFeetPerMetre = 3.28084;

int FloorToStep(double v, double step) {
  return static_cast<int>(std::floor(v / step + 1e-9) * step);
}


}  // namespace

double StoppingSightDistanceFt(double v, double t, double a) {
  return 1.47 * v * t + 1.075 * v * v / a;
}

double MaxSpeedForSightDistance(double distance_m, double t, double a) {
  // Solve 1.075/a V^2 + 1.47 t V - d = 0 for the positive root.
  double d = distance_m * kFeetPerMetre;
  double qa = 1.075 / a;
  double qb = 1.47 * t;
  return (-qb + std::sqrt(qb * qb + 4 * qa * d)) / (2 * qa);
}

double PostedLimitMph(const Telemetry& t, const SceneFacts& s) {
  if (t.speed_limit_mph) return *t.speed_limit_mph;
  RoadType road = s.road_type != RoadType::kUnknown ? s.road_type : t.road_type;
  return road == RoadType::kUrban ? 30 : 65;
}

SpeedRecommendation RecommendSpeed(const SceneFacts& scene, const Telemetry& telemetry,
                                   const SpeedPolicyParams& p) {
  SpeedRecommendation r;
  r.posted_limit_mph = PostedLimitMph(telemetry, scene);
  r.wet = scene.weather == Weather::kRain;
  r.decel_ftps2 = r.wet ? p.decel_wet_ftps2 : p.decel_dry_ftps2;

  double best = r.posted_limit_mph;
  r.limiter = scene.Empty() ? SpeedLimiter::kNoScene : SpeedLimiter::kPostedLimit;
  auto bind = [&](double cap, SpeedLimiter why) {
    if (cap < best - 1e-9) {
      best = cap;
      r.limiter = why;
    }
  };

  std::optional<double> vis = scene.visibility_m;
  bool night_bound = false;
  if (scene.light == Light::kNight && (!vis || *vis > p.night_visibility_cap_m)) {
    vis = p.night_visibility_cap_m;
    night_bound = true;
  }
  if (vis) {
    r.visibility_m = vis;
    r.sight_limit_mph = MaxSpeedForSightDistance(*vis, p.reaction_s, r.decel_ftps2);
    bind(*r.sight_limit_mph, night_bound ? SpeedLimiter::kNight : SpeedLimiter::kVisibility);
  }
  if (r.wet) bind(r.posted_limit_mph * p.wet_limit_fraction, SpeedLimiter::kWetRoad);
  if (scene.traffic == Traffic::kHeavy) {
    bind(std::min(best, r.posted_limit_mph) - p.heavy_traffic_reduction_mph,
         SpeedLimiter::kTraffic);
  }
  if (scene.pedestrians && *scene.pedestrians > 0 && scene.road_type == RoadType::kUrban) {
    bind(std::min(best, r.posted_limit_mph) - p.pedestrian_reduction_mph,
         SpeedLimiter::kPedestrians);
  }

  r.speed_mph = std::max(FloorToStep(best, p.step_mph), static_cast<int>(p.min_speed_mph));
  return r;
}

std::string SpeedReason(const SpeedRecommendation& r, const SceneFacts& scene, Units units) {
  const std::string limit = FormatSpeed(r.posted_limit_mph, units);
  switch (r.limiter) {
    case SpeedLimiter::kNoScene:
      return "I can't see the road right now, so I'm going by the posted limit of " + limit;
    case SpeedLimiter::kPostedLimit:
      // In fog on a slow street the limit can bind before visibility does:
      // say so without calling the conditions good.
      if (scene.weather == Weather::kFog && r.visibility_m) {
        return "even in this fog you can see about " + VisibilityWords(*r.visibility_m).substr(6) +
               ", enough to stop from the posted limit of " + limit;
      }
      return "conditions look good" +
             (r.visibility_m ? " with visibility " + VisibilityWords(*r.visibility_m) : "") +
             ", so the posted limit of " + limit + " is safe";
    case SpeedLimiter::kVisibility:
      return std::string(scene.weather == Weather::kFog ? "fog limits visibility to "
                                                        : "visibility is ") +
             VisibilityWords(*r.visibility_m) + (r.wet ? " on a wet road" : "") +
             ", and at that speed you can stop within what you can see";
    case SpeedLimiter::kNight:
      return "at night your headlights reach " + VisibilityWords(*r.visibility_m) +
             ", and at that speed you can stop within what they light";
    case SpeedLimiter::kWetRoad:
      return "the road is wet and braking takes longer, so about a third below the " + limit +
             " limit is safer";
    case SpeedLimiter::kTraffic:
      return "traffic is heavy, so a little below the limit leaves you room to react";
    case SpeedLimiter::kPedestrians:
      return "there are pedestrians nearby, so a little slower gives you time to react";
    case SpeedLimiter::kDriverPreference:
      return "that is what you chose here before";
  }
  return "";
}

}  // namespace scadas
