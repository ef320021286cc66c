// BeliefSnapshot: what a turn's view of the road rests on (the scene belief's
// state at the turn, agent/scene_belief.hpp); the TurnTrace shows it.
#pragma once

#include <nlohmann/json_fwd.hpp>
#include <optional>
#include <string>

#include "scadas/core/scene.hpp"
#include "scadas/core/scene_analyzer.hpp"

namespace scadas {

struct BeliefSnapshot {
  WeatherProbabilities weather;  // what the belief holds: the camera weighed with the signals
  WeatherProbabilities camera_weather;  // the camera's frames alone
  CarSignals signals;                   // the car's signals the belief saw last
  // The signals' likelihood of each weather, normalised; set when a signal
  // that is on weighed in (else the belief is the camera's).
  std::optional<WeatherProbabilities> signals_likelihood;
  Weather weather_call = Weather::kUnknown;  // the most probable, kUnknown when flat
  double p_night = 0.5;
  Light light = Light::kUnknown;
  std::optional<double> visibility_low_m, visibility_mid_m, visibility_high_m;
  int frames = 0;                         // frames fused since the last reset
  double span_s = 0;                      // seconds between the oldest and newest of them
  int resets = 0;                         // view changes so far
  std::string last_reset;                 // why the last one happened
  std::optional<Weather> driver_weather;  // the driver said so (overrides the camera)
  bool assumes_wet = false;  // the policy plans a wet road though the likeliest weather is clear
  std::string source;        // where the newest reading came from
};
void to_json(nlohmann::json& j, const BeliefSnapshot& s);

}  // namespace scadas
