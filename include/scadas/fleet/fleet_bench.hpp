// `scadas fleet bench`: a synthetic fleet against a real PostgreSQL, in a
// scratch database on the operator's server (created, and dropped after).
//
//  1. Replication: N vehicles x M drivers on a few edges, each car writing
//     turns (scene, recommendation, decision) as the agent does while its
//     replicator drains the outbox: the lag from append to the fleet's
//     acknowledgement, p50 and p99. Then outboxes full of rows drained at
//     once: the write rate PostgreSQL sustains.
//  2. Lookup: fleet_decisions bulk-loaded (generate_series) to each row count,
//     then fleet_place_summaries on random routes: p50 and p99.
#pragma once

#include <string>
#include <vector>

#include "scadas/core/status.hpp"

namespace scadas {

struct FleetBenchOptions {
  int vehicles = 8;
  int drivers = 4;            // per vehicle
  int edges = 6;              // the replication phase's routes
  int turns = 300;            // per vehicle, written live
  int turn_interval_ms = 10;  // between one car's turns
  int drain_rows = 20'000;    // per vehicle, drained at once
  std::vector<long long> lookup_rows = {1'000'000, 10'000'000};
  int lookup_edges = 2000;  // the edges the bulk rows spread over
  int route_edges = 4;      // edges one lookup asks for (a car's route)
  int lookups = 200;
  bool keep = false;  // keep the scratch database
};

struct FleetLookupFigures {
  long long rows = 0;
  double load_s = 0;  // bulk load to this count
  double p50_ms = 0, p99_ms = 0;
  double summaries_per_lookup = 0;
};

struct FleetBenchReport {
  std::string database;
  int vehicles = 0, drivers = 0;
  long long live_rows = 0;
  double lag_p50_ms = 0, lag_p99_ms = 0, lag_max_ms = 0;
  long long drained_rows = 0;
  double drain_s = 0, write_rows_per_s = 0;
  std::vector<FleetLookupFigures> lookups;
};

Result<FleetBenchReport> RunFleetBench(const std::string& url, const FleetBenchOptions& options);

}  // namespace scadas
