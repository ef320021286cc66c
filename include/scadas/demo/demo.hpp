// The demo: SUMO, the bridge and the agent together, with a scripted driver.
//
// RunDemo starts the bridge (in-process, on its own thread, over real ZeroMQ
// sockets on free ports), connects a SumoVehicle and an Agent with the local
// modules, and drives `laps` laps of the scenario's loop. At fixed places on
// every lap the driver asks for a speed recommendation, confirms it (and on
// the first lap at one place modifies it), and asks scene and status
// questions. After each confirmed set_speed it watches the ego settle in SUMO
// and records the speed reached and whether a slower leader held it back.
// The scene the agent sees is the camera renderer's ground truth for the
// newest frame (no vision module is involved).
#pragma once

#include <atomic>
#include <cstdint>
#include <iosfwd>
#include <map>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "scadas/core/adas_function.hpp"
#include "scadas/core/clock.hpp"
#include "scadas/core/scene.hpp"
#include "scadas/core/scene_analyzer.hpp"
#include "scadas/core/status.hpp"
#include "scadas/core/units.hpp"
#include "scadas/sim/sim_bridge.hpp"

namespace scadas {

class SceneMemory;

struct DemoOptions {
  std::string scenario = "highway";  // highway or downtown
  int laps = 3;
  std::optional<Weather> weather;  // whole run; default: the scenario's schedule
  std::uint32_t driver_seed = 1;   // the simulated driver's wipers and lights (BridgeOptions)
  double pace = 30;                // simulated seconds per wall second
  double timeout_s = 110;          // wall-clock limit for the whole run
  double settle_s = 30;            // simulated seconds to watch a set_speed settle
  Units units = Units::kImperial;
  std::string sumo_binary = "sumo";
  // The scene memory the agent recalls and records in (borrowed; null: none).
  // With it the driver's lap-1 decision at a place comes back on later laps.
  SceneMemory* memory = nullptr;
  // Reads each turn's camera frame (borrowed; must outlive the run). Null:
  // the renderer's ground truth is the scene (no vision in the loop).
  SceneAnalyzer* vision = nullptr;
  bool reuse_remembered_views = true;  // AgentOptions::reuse_remembered_views
  // Once set (borrowed; e.g. the CLI's SIGINT/SIGTERM flag) the run ends at
  // the next wait for a place, with the laps so far and `stopped` true.
  const std::atomic<bool>* stop = nullptr;
  // The run's clock (borrowed), handed to the bridge, the vehicle and the agent.
  const Clock* clock = &Clock::Real();
};

struct DemoCommand {
  FunctionCall call;
  bool ok = false;
  std::string error;
  std::optional<double> reached_mph;  // set_speed only
  bool leader_limited = false;
};

struct DemoRevisit {
  std::string place;  // "edge@pos"
  std::string weather;
  std::vector<double> recommended_mph;  // lap by lap
  // Lap by lap: the policy on the renderer's true facts of the newest frame
  // at the request, and by how much the recommendation exceeded it (0 when
  // at or below it).
  std::vector<double> truth_mph;
  std::vector<double> over_truth_mph;
};

struct DemoSummary {
  std::string scenario;
  int laps = 0;  // laps driven
  int turns = 0;
  std::vector<DemoCommand> commands;
  std::vector<DemoRevisit> revisits;
  double max_revisit_spread_mph = 0;
  // The largest amount by which a recommendation exceeded the speed policy
  // on the renderer's true facts (0: never faster than the truth allows).
  double max_over_truth_mph = 0;
  int recommendations = 0;  // recommendations compared with the truth
  // Where the scenes of the turns came from: "vision", "memory" (a view seen
  // here before, vision skipped) or "truth" (no vision configured).
  std::map<std::string, int> scene_sources;
  BridgeStats bridge;
  double wall_s = 0;
  std::string error;  // set when the run ended early (e.g. SUMO died)
  bool stopped = false;  // DemoOptions::stop ended the run (not an error)
};

// How a set_speed played out, from telemetry samples taken after the ack
// (first sample: the moment of the ack).
struct SpeedSample {
  double time_s = 0;
  double speed_mph = 0;
  std::optional<double> leader_gap_m;  // vehicle ahead in the lane, if any
  std::optional<double> leader_speed_mph;
};
struct SettleOutcome {
  double reached_mph = 0;  // last speed if settled (within 1 mph), else the best toward the target
  bool settled = false;
  bool leader_limited = false;  // not settled, and a slower leader within 80 m at the end
};
SettleOutcome ClassifySettling(const std::vector<SpeedSample>& samples, double target_mph);

// The DESIGN.md `scadas demo --json` object (plus "wall_s", "bridge" and,
// on failure, "error").
void to_json(nlohmann::json& j, const DemoSummary& s);

// Runs the demo, writing the dialogue ("you> ..." / "scadas> ...") to
// `dialogue` and a progress line per place to `progress`. Returns the summary
// also when the run ended early (summary.error says why); a non-ok Status
// only when nothing could start (unknown scenario, no sumo, ports).
Result<DemoSummary> RunDemo(const DemoOptions& options, std::ostream& dialogue,
                            std::ostream& progress);

}  // namespace scadas
