// The demo: SUMO, the bridge and the agent together, with a scripted driver.
//
// RunDemo starts the bridge (in-process, on its own thread, over real ZeroMQ
// sockets on free ports), connects a SumoVehicle and an Agent with the local
// modules, and drives `laps` laps of the scenario's loop. At fixed places on
// every lap the driver asks for a speed recommendation, confirms it (and on
// the first lap at one place modifies it), and asks scene and status
// questions. After each confirmed set_speed it waits, before driving on to the
// next place, until the ego holds the set speed (within 1 mph) in SUMO, for at
// most SettleBoundS; it records the speed reached or, when the bound came
// first, that the car was still accelerating or braking, or held back.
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

#include "scadas/core/clock.hpp"
#include "scadas/core/function_call.hpp"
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
  // Simulated seconds added to every set_speed's SettleBoundS (a test's
  // slack; 0 for the demo).
  double extra_settle_s = 0;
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

// How a set_speed's wait ended.
enum class SettleState {
  kReached,        // within 1 mph of the set speed, held
  kAccelerating,   // the bound came first, below the set speed, the road clear
  kBraking,        // the bound came first, above the set speed
  kLeaderLimited,  // the bound came first behind a slower vehicle
  kHeldBelow,      // the bound came first below the set speed, no longer gaining, and no
                   // slower leader in sight (SUMO's ACC following traffic beyond it)
};
// "reached", "still_accelerating", "still_braking", "leader_limited", "held_below"
const char* ToString(SettleState s);

struct DemoCommand {
  FunctionCall call;
  bool ok = false;
  std::string error;
  // set_speed only: the speed reached, when it was (or a slower leader
  // capped it, as a real ACC would); nullopt while still on the way.
  std::optional<double> reached_mph;
  bool leader_limited = false;
  std::optional<SettleState> settle;  // set_speed only
  std::optional<double> speed_mph;    // when the wait ended
  double settle_s = 0;                // simulated seconds waited
  double settle_bound_s = 0;          // and the most it would have waited
};

// How a set_speed's wait ended, in words: "reached 65.0 mph in 14 s", "still
// accelerating, at 56.9 mph after 30 s (the wait's bound)", ... (the progress
// line and the summary).
std::string SettleWords(const DemoCommand& d);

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
  int recommendations = 0;     // recommendations compared with the truth
  int set_speeds = 0;          // acknowledged set_speed commands
  int set_speeds_reached = 0;  // of those, settle == kReached
  // Where the scenes of the turns came from: "vision", "memory" (a view seen
  // here before, vision skipped) or "truth" (no vision configured).
  std::map<std::string, int> scene_sources;
  BridgeStats bridge;
  double wall_s = 0;
  std::string error;     // set when the run ended early (e.g. SUMO died)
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
  double speed_mph = 0;    // the last sample's
  bool settled = false;
  bool leader_limited = false;  // not settled, and a slower leader within 80 m at the end
  SettleState state = SettleState::kAccelerating;
};
SettleOutcome ClassifySettling(const std::vector<SpeedSample>& samples, double target_mph);

// The most simulated seconds the demo waits for the ego to go from
// `from_mph` to `to_mph`: the change at a gentle 1.0 m/s^2 (the ego's ACC
// pulls at most 2.0 m/s^2 and eases off near the set speed), plus 10 s for
// the last mph and traffic. 20 -> 65 mph: 30 s; a 5 mph change: 12 s.
double SettleBoundS(double from_mph, double to_mph);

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
