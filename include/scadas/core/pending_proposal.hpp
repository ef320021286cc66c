// PendingProposal: a change the agent offered and the driver has not yet
// decided on. The confirmation gate (agent/) holds it; modules read it.
#pragma once

#include <optional>
#include <string>

#include "scadas/core/function_call.hpp"
#include "scadas/core/scene.hpp"

namespace scadas {

struct PendingProposal {
  FunctionCall call;
  double created_s = 0;                // session clock when proposed
  SceneFacts scene;                    // conditions it was made for
  Telemetry telemetry;                 // where it was made (map anchor)
  std::string reason;                  // why it was proposed, for "why?"
  std::optional<long long> memory_id;  // scene-memory recommendation row, when recorded
};

}  // namespace scadas
