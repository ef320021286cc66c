#include "scadas/sim/virtual_vehicle.hpp"

#include <algorithm>
#include <cmath>
#include <nlohmann/json.hpp>

#include "scadas/core/adas_functions.hpp"
#include "scadas/core/units.hpp"

namespace scadas {

VirtualVehicle::VirtualVehicle(Telemetry initial, VirtualVehicleOptions options)
    : state_(std::move(initial)), options_(options) {
  if (options_.weather) {
    driver_.emplace(options_.driver_seed);
    state_.signals =
        driver_->Update(state_.time_s, *options_.weather, options_.visibility_m, options_.night);
  }
}

Status VirtualVehicle::SetSignals(const nlohmann::json& fields) {
  CarSignals next = state_.signals;
  if (Status s = CarSignalsFromJson(fields, &next); !s.ok()) return s;
  state_.signals = next;
  driver_.reset();  // a person works them now
  return Status::Ok();
}

Status VirtualVehicle::Override(const nlohmann::json& fields) {
  Telemetry next = state_;
  if (Status s = TelemetryFromJson(fields, &next); !s.ok()) return s;
  state_ = next;
  // Signals given on a replay line are the recording's: no driver of ours.
  for (const char* key : {"wipers", "wipers_auto", "headlights", "fog_lights", "outside_temp_c"}) {
    if (fields.contains(key)) driver_.reset();
  }
  return Status::Ok();
}

CommandResult VirtualVehicle::Apply(const FunctionCall& call) {
  CommandResult r{call, true, "", std::nullopt};
  if (const AdasFunctionSpec* f = FindAdasFunction(call.name); f != nullptr && f->apply) {
    f->apply(call, &state_);
  } else {
    r.ok = false;
    r.error = "the vehicle has no function '" + call.name + "'";
  }
  return r;
}

void VirtualVehicle::AdvanceBetweenTurns() {
  state_.time_s += options_.seconds_per_turn;
  if (driver_) {
    state_.signals =
        driver_->Update(state_.time_s, *options_.weather, options_.visibility_m, options_.night);
  }
  if (!state_.set_speed_mph) return;
  double target = *state_.set_speed_mph;
  double max_change = options_.accel_mps2 * options_.seconds_per_turn / kMpsPerMph;
  double diff = std::clamp(target - state_.speed_mph, -max_change, max_change);
  state_.speed_mph += diff;
  // Distance along the edge, so repeated turns do not all sit on one spot.
  state_.pos_m += state_.speed_mph * kMpsPerMph * options_.seconds_per_turn;
}

Result<Telemetry> PresetTelemetry(const std::string& scenario) {
  Telemetry t;
  if (scenario == "highway") {
    t.speed_mph = 62;
    t.set_speed_mph = 62;
    t.speed_limit_mph = 65;
    t.road_type = RoadType::kHighway;
    t.edge = "hw_north";
    t.lane = 1;
  } else if (scenario == "downtown") {
    t.speed_mph = 30;
    t.set_speed_mph = 30;
    t.speed_limit_mph = 35;
    t.road_type = RoadType::kUrban;
    t.edge = "main_st";
  } else {
    return Status::InvalidArgument("unknown scenario '" + scenario +
                                   "' (expected highway or downtown)");
  }
  return t;
}

}  // namespace scadas
