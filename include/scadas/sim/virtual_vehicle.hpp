// VirtualVehicle: a car without a simulator. Commands are applied to a small
// kinematic model so the next turn sees them (chat, replay, tests).
#pragma once

#include <cstdint>
#include <nlohmann/json_fwd.hpp>
#include <optional>
#include <string>

#include "scadas/core/function_call.hpp"
#include "scadas/core/scene.hpp"
#include "scadas/core/status.hpp"
#include "scadas/core/vehicle.hpp"
#include "scadas/sim/simulated_driver.hpp"

namespace scadas {

struct VirtualVehicleOptions {
  double seconds_per_turn = 5;  // simulated time between two turns
  double accel_mps2 = 1.5;      // how quickly the speed follows the set speed
  // The weather the car drives in (chat/serve --no-sim --weather): a
  // simulated driver then works the wipers and lights in it from the first
  // turn on (simulated_driver.hpp). Unset: the car reports no signals
  // unless told (a replay line, SetSignals).
  std::optional<Weather> weather;
  std::optional<double> visibility_m;
  bool night = false;
  std::uint32_t driver_seed = 1;
};

class VirtualVehicle final : public Vehicle {
 public:
  explicit VirtualVehicle(Telemetry initial, VirtualVehicleOptions options = {});

  // Overrides state with fields given on a replay line ("carry over until changed").
  Status Override(const nlohmann::json& telemetry_fields);

  Result<Telemetry> ReadTelemetry() override { return state_; }
  CommandResult Apply(const FunctionCall& call) override;
  void AdvanceBetweenTurns() override;
  // The signals given (the page's POST /api/signals): the fields present
  // replace the car's, and from then on they stay as given (the simulated
  // driver, if any, stops working them).
  Status SetSignals(const nlohmann::json& fields) override;

 private:
  Telemetry state_;
  VirtualVehicleOptions options_;
  std::optional<SimulatedDriver> driver_;
};

// A starting state for a road preset: "highway" (65 mph limit) or "downtown"
// (35 mph limit). kInvalidArgument for other names.
Result<Telemetry> PresetTelemetry(const std::string& scenario);

}  // namespace scadas
