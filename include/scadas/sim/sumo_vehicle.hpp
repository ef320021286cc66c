// SumoVehicle: the Vehicle the agent drives when the simulator bridge runs.
//
// It subscribes to the bridge's PUB socket (telemetry and frames, received on
// a background thread that keeps only the newest of each) and sends commands
// over REQ with a timeout. Apply reports ok only after the bridge's ack; a
// silent bridge, a dead SUMO or stale telemetry give kUnavailable, so the
// agent never acts on state it cannot trust. No ZeroMQ type in this header.
// Not thread-safe for callers: one agent thread uses it.
#pragma once

#include <functional>
#include <memory>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>

#include "scadas/core/clock.hpp"
#include "scadas/core/vehicle.hpp"
#include "scadas/sim/sim_bridge.hpp"

namespace scadas {

struct SumoVehicleOptions {
  std::string telemetry_endpoint = kDefaultTelemetryEndpoint;  // the bridge's PUB
  std::string command_endpoint = kDefaultCommandEndpoint;      // the bridge's REP
  double command_timeout_s = 2;  // no ack within this: the command failed
  double stale_after_s = 1.5;    // no telemetry for this long (wall): unavailable
  // Ages telemetry and bounds waits (borrowed). The bridge's mono_time_s is
  // compared with it, so across processes it must be the real clock.
  const Clock* clock = &Clock::Real();
};

class SumoVehicle final : public Vehicle {
 public:
  // Connects both sockets (ZeroMQ connects lazily, so this succeeds without
  // a bridge; ReadTelemetry then says the bridge is silent).
  static Result<std::unique_ptr<SumoVehicle>> Connect(const SumoVehicleOptions& options);
  ~SumoVehicle() override;
  SumoVehicle(const SumoVehicle&) = delete;
  SumoVehicle& operator=(const SumoVehicle&) = delete;

  // The newest telemetry; kUnavailable when none arrived within stale_after_s
  // or the bridge marked it invalid (SUMO died, ego not in the network).
  Result<Telemetry> ReadTelemetry() override;
  // Sends {"id","name","arguments"}; ok only with the bridge's {"ok": true}.
  CommandResult Apply(const FunctionCall& call) override;
  std::optional<std::string> LatestFrameJpeg() override;
  // The last kKeptFrames frames (a few seconds at the bridge's 2 Hz).
  std::vector<CameraFrame> RecentFrames() override;
  static constexpr int kKeptFrames = 12;

  // The newest telemetry message as the bridge sent it (leader, weather,
  // scene, error...), or null before the first.
  nlohmann::json LatestTelemetryJson();
  // Ground truth of the newest frame (the renderer's SceneFacts), if any.
  std::optional<SceneFacts> LatestSceneTruth();
  // Waits (wall time) until telemetry satisfies `done`; kUnavailable if the
  // bridge goes silent or invalid first, kOutOfRange on timeout.
  Result<Telemetry> WaitFor(const std::function<bool(const Telemetry&)>& done, double timeout_s);

 private:
  struct Impl;
  explicit SumoVehicle(std::unique_ptr<Impl> impl);
  std::unique_ptr<Impl> impl_;
};

}  // namespace scadas
