// to_json(AuditEntry), declared in scene_memory.hpp.
#include <nlohmann/json.hpp>

#include "scadas/memory/scene_memory.hpp"

namespace scadas {

void to_json(nlohmann::json& j, const AuditEntry& e) {
  j = {{"scene_id", e.scene_id}, {"recommendation_id", e.recommendation_id},
       {"driver", e.driver},     {"session", e.session},
       {"when", e.when},         {"edge", e.edge},
       {"lane", e.lane},         {"pos_m", e.pos_m},
       {"scene", e.facts},       {"decision", e.decision},
       {"executed", e.executed}};
  j["recommended_mph"] = e.recommended_mph ? nlohmann::json(*e.recommended_mph) : nlohmann::json();
  j["final_mph"] = e.final_mph ? nlohmann::json(*e.final_mph) : nlohmann::json();
}

}  // namespace scadas
