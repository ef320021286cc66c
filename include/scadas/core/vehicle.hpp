// Vehicle: what the agent reads telemetry from and sends confirmed commands to.
//
// Two implementations, both in sim/: the virtual vehicle (no simulator:
// commands are applied to a small kinematic model so the next turn sees them)
// and the SUMO bridge. The agent validates every call before Apply; Apply reports
// ok only once the vehicle acknowledged the change.
#pragma once

#include <memory>
#include <nlohmann/json_fwd.hpp>
#include <optional>
#include <string>
#include <vector>

#include "scadas/core/function_call.hpp"
#include "scadas/core/scene.hpp"
#include "scadas/core/status.hpp"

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
  // Sets the car's own signals (wipers, lights, outside_temp_c: the fields
  // of CarSignalsFromJson) where a person works them by hand (the virtual
  // car); kFailedPrecondition where the car reports its own (the simulator).
  virtual Status SetSignals(const nlohmann::json& /*fields*/) {
    return Status::FailedPrecondition("this car reports its own signals; they cannot be set");
  }
};

}  // namespace scadas
