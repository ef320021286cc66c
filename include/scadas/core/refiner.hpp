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

#include "scadas/core/metadata.hpp"
#include "scadas/core/status.hpp"

namespace scadas {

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

}  // namespace scadas
