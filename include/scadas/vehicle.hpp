// Vehicle: what the agent reads telemetry from and sends confirmed commands to.
//
// Two implementations: the virtual vehicle here (no simulator: commands are
// applied to a small kinematic model so the next turn sees them) and the SUMO
// bridge (sim/). The agent validates every call before Apply; Apply reports
// ok only once the vehicle acknowledged the change.
#pragma once

#include <memory>
#include <nlohmann/json_fwd.hpp>
#include <optional>
#include <string>
#include <vector>

#include "scadas/adas_function.hpp"
#include "scadas/scene.hpp"
#include "scadas/status.hpp"

namespace scadas {

// One camera frame and where and when it was taken (the scene belief fuses
// the frames of the last seconds).
struct CameraFrame {
  double time_s = 0;  // simulated / session seconds
  std::string edge;   // map anchor of the ego when it was taken, "" if unknown
  std::string jpeg;
};

class Vehicle {
 public:
  virtual ~Vehicle() = default;
  // Latest telemetry; kUnavailable when the source is dead or silent.
  virtual Result<Telemetry> ReadTelemetry() = 0;
  // Applies an already validated call; ok only after the vehicle's ack.
  virtual CommandResult Apply(const FunctionCall& call) = 0;
  // The latest camera frame as JPEG bytes, when the vehicle has a camera.
  virtual std::optional<std::string> LatestFrameJpeg() { return std::nullopt; }
  // The frames of the last seconds, oldest first; empty when the vehicle
  // keeps no history (the agent then reads LatestFrameJpeg alone).
  virtual std::vector<CameraFrame> RecentFrames() { return {}; }
  // Lets time pass between turns (the virtual vehicle integrates its speed).
  virtual void AdvanceBetweenTurns() {}
};

struct VirtualVehicleOptions {
  double seconds_per_turn = 5;  // simulated time between two turns
  double accel_mps2 = 1.5;      // how quickly the speed follows the set speed
};

class VirtualVehicle final : public Vehicle {
 public:
  explicit VirtualVehicle(Telemetry initial, VirtualVehicleOptions options = {});

  // Overrides state with fields given on a replay line ("carry over until changed").
  Status Override(const nlohmann::json& telemetry_fields);

  Result<Telemetry> ReadTelemetry() override { return state_; }
  CommandResult Apply(const FunctionCall& call) override;
  void AdvanceBetweenTurns() override;

 private:
  Telemetry state_;
  VirtualVehicleOptions options_;
};

// A starting state for a road preset: "highway" (65 mph limit) or "downtown"
// (35 mph limit). kInvalidArgument for other names.
Result<Telemetry> PresetTelemetry(const std::string& scenario);

}  // namespace scadas
