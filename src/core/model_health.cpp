// The names FallbackReason and ModelHealthReport go by in traces and JSON.
#include "scadas/core/model_health.hpp"

#include <cmath>
#include <nlohmann/json.hpp>

#include "scadas/core/module_usage.hpp"

namespace scadas {

std::string_view ToString(FallbackReason r) {
  switch (r) {
    case FallbackReason::kUnreachable:
      return "unreachable";
    case FallbackReason::kTooSlow:
      return "too_slow";
    case FallbackReason::kUnusable:
      return "unusable";
    case FallbackReason::kNoTools:
      return "no_tools";
    case FallbackReason::kNoImages:
      return "no_images";
    case FallbackReason::kSetAside:
      return "set_aside";
  }
  return "unusable";
}

void to_json(nlohmann::json& j, const ModelHealthReport& r) {
  j = {{"standing", r.standing == ModelStanding::kInUse ? "in_use" : "set_aside"},
       {"bad_turns_in_a_row", r.bad_turns_in_a_row},
       {"deadline_s", std::round(r.deadline_s * 1000) / 1000},
       {"probes", r.probes}};
  if (!r.last_trouble.empty()) j["last_trouble"] = r.last_trouble;
  if (r.set_aside_this_turn) j["set_aside_this_turn"] = true;
  if (r.taken_back_this_turn) j["taken_back_this_turn"] = true;
  j["context_tokens"] = r.context_tokens > 0 ? nlohmann::json(r.context_tokens) : nlohmann::json();
  if (!r.context_source.empty()) j["context_source"] = r.context_source;
}

}  // namespace scadas
