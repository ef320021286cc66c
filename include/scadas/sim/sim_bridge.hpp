// SimBridge: SUMO on one side (TraCI), the agent on the other (ZeroMQ).
//
// The bridge starts `sumo` with a scenario, steps it, and publishes on a PUB
// socket (default tcp://127.0.0.1:5556):
//   ["telemetry", json]                 at telemetry_hz of simulated time
//   ["frame", json header, jpeg bytes]  at frame_hz of simulated time
// and answers commands on a REP socket (default tcp://127.0.0.1:5557):
//   {"id", "name", "arguments"} -> {"id", "ok", "applied"} or {"id", "ok": false, "error"}
// set_speed sets the ego's desired (ACC set) speed, set_following_distance its
// time headway, set_lane_keeping whether it may change lanes on its own.
// Telemetry carries the car's signals (wipers, headlights, fog lights,
// outside_temp_c) as a simulated driver sets them in the scenario's weather.
// Every message carries "mono_time_s" (CLOCK_MONOTONIC seconds, comparable
// between processes on one machine), "sim_time_s" and "valid".
//
// No ZeroMQ or TraCI type crosses this header (pimpl). Start() and the
// destructor run on the caller's thread; Run() may run on another thread,
// RequestStop() is safe from any thread.
#pragma once

#include <sys/types.h>

#include <atomic>
#include <cstdint>
#include <memory>
#include <nlohmann/json_fwd.hpp>
#include <optional>
#include <string>

#include "scadas/core/clock.hpp"
#include "scadas/core/scene.hpp"
#include "scadas/core/status.hpp"

namespace scadas {

inline constexpr const char* kDefaultTelemetryEndpoint = "tcp://127.0.0.1:5556";
inline constexpr const char* kDefaultCommandEndpoint = "tcp://127.0.0.1:5557";

struct BridgeOptions {
  // A built-in scenario (highway, downtown) ...
  std::string scenario = "highway";
  // ... or the user's own SUMO config and the id of the vehicle to drive.
  std::string sumocfg;
  std::string ego_id = "ego";
  // Overrides the scenario's weather schedule for the whole run.
  std::optional<Weather> weather;
  std::optional<double> visibility_m;  // with `weather`: overrides its default
  bool night = false;
  // The simulated driver who works the wipers and lights (their habits and
  // which showers they forget the wipers in): the same seed, the same
  // signals (simulated_driver.hpp).
  std::uint32_t driver_seed = 1;
  std::string pub_endpoint = kDefaultTelemetryEndpoint;
  std::string rep_endpoint = kDefaultCommandEndpoint;
  double telemetry_hz = 10;  // per simulated second
  double frame_hz = 2;       // per simulated second; 0: no frames
  // Simulated seconds per wall second; 0 runs as fast as SUMO can. Before the
  // ego enters the network the bridge always runs as fast as it can.
  double pace = 1;
  double max_sim_s = 0;  // stop at this simulated time; 0: run until stopped
  std::string sumo_binary = "sumo";
  // Run() also ends, as on RequestStop(), once this flag is set (borrowed;
  // e.g. the CLI's SIGINT/SIGTERM flag, which a signal handler may set).
  const std::atomic<bool>* stop = nullptr;
  // The clock of mono_time_s stamps, the pace and the stats (borrowed).
  const Clock* clock = &Clock::Real();
};

// Counted from the moment the ego enters the network (before that SUMO runs
// unpaced and nothing is drawn), except steps and sim_s, which are totals.
struct BridgeStats {
  long steps = 0;
  long telemetry = 0;
  long frames = 0;
  long commands = 0;
  double sim_s = 0;
  double wall_s = 0;
  double cpu_s = 0;       // this process's CPU time while running (all threads)
  double sumo_cpu_s = 0;  // the sumo process's CPU time (from /proc), if readable
  double render_ms = 0;   // mean per frame
};
void to_json(nlohmann::json& j, const BridgeStats& s);

// Where the scenario files live: $SCADAS_SCENARIO_DIR, else the source tree's sim/scenarios.
std::string ScenarioDirectory();

// A TCP port on 127.0.0.1 that is free right now (for tests and the demo).
Result<int> FreeLocalPort();

class SimBridge {
 public:
  // Starts sumo, connects TraCI and binds both sockets. kNotFound when the
  // scenario or sumo is missing, kUnavailable when sumo fails to start,
  // kIOError when a port is taken.
  static Result<std::unique_ptr<SimBridge>> Start(const BridgeOptions& options);
  ~SimBridge();
  SimBridge(const SimBridge&) = delete;
  SimBridge& operator=(const SimBridge&) = delete;

  // Steps the simulation until RequestStop(), max_sim_s, the ego's route
  // ending, or SUMO failing. Returns ok for the first three; kUnavailable
  // (with what happened to sumo) when SUMO died or stopped answering, after
  // publishing a last telemetry message with "valid": false.
  Status Run();
  void RequestStop();
  BridgeStats stats() const;
  pid_t sumo_pid() const;

 private:
  struct Impl;
  explicit SimBridge(std::unique_ptr<Impl> impl);
  std::unique_ptr<Impl> impl_;
};

}  // namespace scadas
