// MemoryHit: a past scene recalled from the scene memory, as the responder
// and the trace see it.
#pragma once

#include <nlohmann/json_fwd.hpp>
#include <optional>
#include <string>

#include "scadas/core/scene.hpp"

namespace scadas {

// A past scene recalled from memory and what the driver decided there.
struct MemoryHit {
  long long scene_id = 0;
  double similarity = 0;
  std::optional<double> confirmed_speed_mph;    // the driver's final value, if any
  std::optional<double> recommended_speed_mph;  // what was proposed there
  std::string decision;                         // "accepted", "rejected", "modified" or ""
  std::string when;                             // ISO-8601 time of the scene
  SceneFacts facts;
  bool same_place = false;
  bool same_conditions = false;
  std::string edge;  // the scene's map anchor (SUMO edge id and position along it)
  double pos_m = 0;
  // Where it was from this turn's position: metres along this road (+ ahead,
  // - behind), set when it is on the same edge; and how long ago, in seconds.
  std::optional<double> road_offset_m;
  std::optional<double> age_s;
};

void to_json(nlohmann::json& j, const MemoryHit& h);

}  // namespace scadas
