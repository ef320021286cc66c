// The operator's questions to the fleet database (`scadas fleet audit`,
// `scadas fleet stats`). They connect with the operator's URL (a role in
// scadas_fleet_operator, or the owner), whose password comes as the
// replicator's does (fleet_url.hpp).
//
// Privacy holds for operators too: a place's choices are shown only where
// at least k distinct drivers are counted; below that, only how many.
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "scadas/core/scene.hpp"
#include "scadas/core/status.hpp"

namespace scadas {

struct FleetAuditQuery {
  std::string edge;
  double pos_m = 0;                // the place: its bucket is floor(pos_m / kPositionBucketM)
  std::optional<Weather> weather;  // nullopt: every weather
  std::optional<Light> light;      // nullopt: day and night
  int k = 5;
};

// One place in one set of conditions.
struct FleetPlaceAudit {
  std::string edge;
  long long pos_bucket = 0;
  std::string weather, light;
  int drivers = 0;     // distinct drivers counted (their latest choice)
  bool shown = false;  // drivers >= k: the figures below are filled
  double median_mph = 0, p25_mph = 0, p75_mph = 0;
  std::vector<std::pair<int, int>> histogram;  // (5 mph bin's low end, drivers), ascending
  // The agent's own recommendations there, across vehicles.
  int recommending_vehicles = 0;
  double recommended_min_mph = 0, recommended_max_mph = 0;
};

// Both below: kFailedPrecondition, saying to run `scadas fleet init`, on a
// database without the fleet schema (or with version 1's).
Result<std::vector<FleetPlaceAudit>> AuditFleetPlace(const std::string& url,
                                                     const FleetAuditQuery& query);

// A place and conditions where vehicles' agents recommended different speeds.
struct FleetInconsistency {
  std::string edge;
  long long pos_bucket = 0;
  std::string weather, light;
  int vehicles = 0;
  double min_mph = 0, max_mph = 0;
};

struct FleetStats {
  long long scenes = 0, recommendations = 0, decisions = 0, commands = 0;
  long long vehicles = 0, drivers = 0, places = 0;  // places: (edge, bucket) with scenes
  int schema_version = 0;
  long long compared_places = 0;          // places+conditions recommended by 2+ vehicles
  long long inconsistent_places = 0;      // of those, where the speeds differ
  std::vector<FleetInconsistency> worst;  // the widest spreads, at most 10
};

Result<FleetStats> ReadFleetStats(const std::string& url);

}  // namespace scadas
