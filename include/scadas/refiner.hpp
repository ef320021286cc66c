// Refiner: a driver's utterance in, a refined query and Metadata out.
//
// The refiner decides what the driver wants (intent and slots) and which
// modules the turn needs (sensing, vision, actuation, memory), as the SC-ADAS
// paper's refinement step does. It never acts: actuation is the actuator's,
// behind the confirmation gate.
#pragma once

#include <memory>
#include <nlohmann/json_fwd.hpp>
#include <optional>
#include <string>
#include <string_view>

#include "scadas/module_usage.hpp"
#include "scadas/scene.hpp"
#include "scadas/status.hpp"

namespace scadas {

enum class Intent {
  kRecommendSpeed,
  kSetSpeed,
  kAdjustSpeed,
  kSetFollowingDistance,
  kSetLaneKeeping,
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

void to_json(nlohmann::json& j, const Metadata& m);
// Parse Metadata as an LLM refiner returns it; unknown intents or wrong slot
// types give kInvalidArgument.
Status MetadataFromJson(const nlohmann::json& j, Metadata* out);

// What the refiner needs to know about the conversation to read a reply such
// as "35" or "yes": which function (if any) awaits the driver's decision.
struct RefinerContext {
  std::optional<std::string> pending_function;  // e.g. "set_speed"
  bool metric_units = false;                    // a bare number means km/h
};

class Refiner {
 public:
  virtual ~Refiner() = default;
  // Never fails on odd text (that is kUnknown with a clarification); fails
  // only when the backend cannot answer (e.g. an LLM endpoint is down).
  virtual Result<RefinedQuery> Refine(std::string_view utterance, const RefinerContext& ctx) = 0;
};

// The deterministic grammar-based refiner of the local backend.
std::unique_ptr<Refiner> MakeLocalRefiner();

// Utterance normalisation as the local refiner applies it, exposed for tests
// and for the memory/audit modules: lower case, punctuation dropped, fillers
// removed, contractions expanded, number words turned into digits
// ("um forty five please" -> "45").
std::string NormalizeUtterance(std::string_view utterance);

// A cheap test, before refinement, of whether the utterance will need the
// camera ("what's a safe speed in this fog", "what do you see"): the agent then
// starts vision beside the refiner instead of after it.
bool LooksSceneRelated(std::string_view utterance);

}  // namespace scadas
