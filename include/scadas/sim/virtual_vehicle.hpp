// VirtualVehicle: a car without a simulator. Commands are applied to a small
// kinematic model so the next turn sees them (chat, replay, tests).
#pragma once

#include <nlohmann/json_fwd.hpp>
#include <string>

#include "scadas/core/adas_function.hpp"
#include "scadas/core/scene.hpp"
#include "scadas/core/status.hpp"
#include "scadas/core/vehicle.hpp"

namespace scadas {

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
