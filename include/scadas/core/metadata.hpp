// Metadata: what a refined request means (intent, slots) and which modules
// the turn needs. Shared by every backend's refiner, the agent and the trace.
#pragma once

#include <map>
#include <nlohmann/json_fwd.hpp>
#include <optional>
#include <string>
#include <string_view>

#include "scadas/core/module_usage.hpp"
#include "scadas/core/scene.hpp"
#include "scadas/core/status.hpp"

namespace scadas {

enum class Intent {
  kRecommendSpeed,
  kSetSpeed,
  kAdjustSpeed,
  kSetFollowingDistance,
  kSetLaneKeeping,
  // A direct request for a function of the ADAS table (adas_functions.hpp)
  // that has no intent of its own: Slots::function names it and
  // Slots::choices holds its arguments. In JSON the intent is the function's
  // name ("intent": "change_lane").
  kCallFunction,
  kQueryScene,
  kQueryStatus,
  kAuditHistory,
  kConfirm,
  kReject,
  kModify,
  kExplain,
  kUnknown,
};

std::string_view ToString(Intent i);
bool ParseIntent(std::string_view s, Intent* out);

// Slots a request may carry. Speeds are in mph whatever unit was said.
struct Slots {
  std::optional<double> speed;       // absolute target speed, mph
  std::optional<double> delta;       // signed speed change, mph
  std::optional<int> gap;            // following distance 1 (closest) .. 4 (farthest)
  std::optional<int> gap_delta;      // relative gap change: +1 farther, -1 closer
  std::optional<bool> enabled;       // lane keeping on / off
  std::optional<std::string> unit;   // "mph" or "km/h" when the driver named one
  std::optional<std::string> topic;  // what a query is about: "set_speed", "limit", "weather", ...
  std::optional<Weather> weather;    // audit filter: "what do I usually set in fog"
  bool here = false;                 // the driver refers to the current place
  // kCallFunction: the function asked for, and its arguments by name
  // ({"direction": "left"}).
  std::optional<std::string> function;
  std::map<std::string, std::string> choices;
  bool operator==(const Slots&) const = default;
};

struct Metadata {
  Intent intent = Intent::kUnknown;
  Slots slots;
  bool sensing_required = false;
  bool vision_required = false;
  bool actuation_required = false;
  bool memory_required = false;
  // Set when the request is ambiguous: the question to ask instead of guessing.
  std::optional<std::string> clarification;
};

struct RefinedQuery {
  std::string utterance;  // as heard
  std::string refined;    // canonical English restatement
  Metadata metadata;
  ModuleUsage usage;
};

// The intent as JSON names it: ToString(m.intent), or the function's name
// for a kCallFunction request ("change_lane").
std::string IntentName(const Metadata& m);

void to_json(nlohmann::json& j, const Metadata& m);
// Parse Metadata as an LLM refiner returns it; unknown intents or wrong slot
// types give kInvalidArgument.
Status MetadataFromJson(const nlohmann::json& j, Metadata* out);

}  // namespace scadas
