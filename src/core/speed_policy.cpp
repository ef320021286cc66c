#include "scadas/core/speed_policy.hpp"

#include <algorithm>
#include <cmath>

#include "scadas/core/road_conditions.hpp"

namespace scadas {
namespace {

constexpr double kFeetPerMetre = 3.28084;

// The weather's row; an unknown weather is taken as clear (a dry road).
const WeatherRow& Row(Weather w) {
  const WeatherRow* r = FindWeather(w);
  return r ? *r : *FindWeather(Weather::kClear);
}

}  // namespace

bool WetsTheRoad(Weather w) {
  const WeatherRow* r = FindWeather(w);
  return r && r->Slippery();
}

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
  r.units = p.units;
  r.step = p.step;
  r.posted_limit_mph = PostedLimitMph(telemetry, scene);
  // Each weather's surface from the table (unknown: dry, as clear).
  const WeatherRow& row = Row(scene.weather);
  r.wet = row.Slippery();
  r.decel_ftps2 = row.decel_ftps2;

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
  if (r.wet) bind(r.posted_limit_mph * row.limit_fraction, SpeedLimiter::kWetRoad);
  r.base_limiter = r.limiter;
  // The reductions come off whatever bound above (less room, not a new
  // ceiling), so they keep the ordering the ceilings have.
  if (scene.traffic == Traffic::kHeavy) {
    bind(std::min(best, r.posted_limit_mph) - p.heavy_traffic_reduction_mph,
         SpeedLimiter::kTraffic);
    r.traffic_reduced = true;
  }
  if (scene.pedestrians && *scene.pedestrians > 0 && scene.road_type == RoadType::kUrban) {
    bind(std::min(best, r.posted_limit_mph) - p.pedestrian_reduction_mph,
         SpeedLimiter::kPedestrians);
    r.pedestrians_reduced = true;
  }

  r.speed_mph = std::max(FloorToStep(best, p.step, p.units), FromUnits(p.step, p.units));
  return r;
}

namespace {

// ", rounded down to 40 MPH (speeds go in 5 MPH steps)" when rounding alone
// put the speed below the limit; "" when it is the limit.
std::string RoundedDown(const SpeedRecommendation& r, Units units) {
  if (SameSpeed(r.speed_mph, r.posted_limit_mph, units)) return "";
  char step[16];
  std::snprintf(step, sizeof step, "%g", r.step);
  return ", rounded down to " + FormatSpeed(r.speed_mph, units) + " (speeds go in " + step + " " +
         UnitName(r.units) + " steps)";
}

// The clause for the constraint the speed came from, before any reduction.
std::string BaseReason(SpeedLimiter why, const SpeedRecommendation& r, const SceneFacts& scene,
                       Units units) {
  const std::string limit = FormatLimit(r.posted_limit_mph, units);
  // The scene's words; a wet recommendation for a scene given as dry speaks
  // of rain's wet road.
  const WeatherRow& w =
      r.wet && !Row(scene.weather).Slippery() ? Row(Weather::kRain) : Row(scene.weather);
  const std::string veil = w.veils_view ? std::string(w.word) : "";
  const std::string on_surface = r.wet ? " on a " + std::string(w.surface) : "";
  switch (why) {
    case SpeedLimiter::kNoScene:
      return "I can't see the road right now, so I'm going by the posted limit of " + limit +
             RoundedDown(r, units);
    case SpeedLimiter::kPostedLimit:
      if (r.traffic_reduced || r.pedestrians_reduced) return "";
      if (!SameSpeed(r.speed_mph, r.posted_limit_mph, units)) {
        return "conditions look good" +
               (r.visibility_m ? " with visibility " + VisibilityWords(*r.visibility_m) : "") +
               ", so I go by the posted limit of " + limit + RoundedDown(r, units);
      }
      return "conditions look good" +
             (r.visibility_m ? " with visibility " + VisibilityWords(*r.visibility_m) : "") +
             ", so the posted limit of " + limit + " is safe";
    case SpeedLimiter::kVisibility:
      return (veil.empty() ? "visibility is " : veil + " limits visibility to ") +
             VisibilityWords(*r.visibility_m) +
             (veil.empty() ? on_surface : " and " + std::string(w.veil_effect)) +
             ", and at that speed you can stop within what you can see";
    case SpeedLimiter::kNight:
      return "at night your headlights reach " + VisibilityWords(*r.visibility_m) + on_surface +
             ", and at that speed you can stop within what they light";
    case SpeedLimiter::kWetRoad:
      return (veil.empty() ? std::string(w.surface_is) : veil + " " + std::string(w.veil_effect)) +
             (!veil.empty() && r.visibility_m
                  ? " and you can see " + VisibilityWords(*r.visibility_m)
                  : std::string()) +
             ", and braking takes longer, so I keep at least " + std::string(w.cap_words) +
             " below the " + limit + " limit";
    case SpeedLimiter::kDriverPreference:
      return "that is what you chose here before";
    case SpeedLimiter::kTraffic:
    case SpeedLimiter::kPedestrians:
      break;
  }
  return "";
}

}  // namespace

std::string SpeedReason(const SpeedRecommendation& r, const SceneFacts& scene, Units units) {
  if (r.limiter == SpeedLimiter::kDriverPreference || r.limiter == SpeedLimiter::kNoScene ||
      (!r.traffic_reduced && !r.pedestrians_reduced)) {
    return BaseReason(r.limiter, r, scene, units);
  }
  // A reduction: what it came off, then why less.
  std::string out = BaseReason(r.base_limiter, r, scene, units);
  std::string below = out.empty() ? " below the limit" : " slower";
  auto add = [&out](const std::string& clause) { out += (out.empty() ? "" : ", and ") + clause; };
  if (r.traffic_reduced) add("traffic is heavy, so a little" + below + " leaves you room to react");
  if (r.pedestrians_reduced) {
    add("there are pedestrians nearby, so a little slower gives you time to react");
  }
  return out;
}

double RevisitOfferMph(double chosen_mph, std::optional<double> recommended_then_mph,
                       double policy_now_mph, Units units) {
  const double cap =
      recommended_then_mph ? RoundToWhole(*recommended_then_mph, units) : policy_now_mph;
  return std::min(RoundToWhole(chosen_mph, units), cap);
}

}  // namespace scadas
