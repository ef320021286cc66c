// Actuator: turns a request or a decision on a pending proposal into an ADAS
// function call.
//
// It produces either a call to execute (only for confirm / modify of a
// pending proposal) or a call to propose (a direct request such as "set speed
// to 40", which the driver must still confirm). The agent, not the actuator,
// checks the gate and validates the call, so an LLM actuator gets the same guard.
#pragma once

#include <memory>
#include <optional>
#include <string>

#include "scadas/core/function_call.hpp"
#include "scadas/core/module_usage.hpp"
#include "scadas/core/pending_proposal.hpp"
#include "scadas/core/refiner.hpp"
#include "scadas/core/scene.hpp"

namespace scadas {

struct ActuatorDecision {
  std::optional<FunctionCall> execute;  // run now: the driver decided on the pending proposal
  std::optional<FunctionCall> propose;  // offer for confirmation
  std::optional<std::string> refusal;   // why neither (spoken to the driver)
  ModuleUsage usage;
};

class Actuator {
 public:
  virtual ~Actuator() = default;
  virtual Result<ActuatorDecision> Decide(const RefinedQuery& query, const PendingProposal* pending,
                                          const Telemetry& telemetry) = 0;
};

}  // namespace scadas
