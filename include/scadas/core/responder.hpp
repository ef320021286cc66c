// Responder: writes the agent's spoken reply, and proposes a change when the
// request calls for one. It never actuates; a proposal goes to the
// confirmation gate and waits for the driver.
#pragma once

#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "scadas/core/function_call.hpp"
#include "scadas/core/memory_hit.hpp"
#include "scadas/core/module_usage.hpp"
#include "scadas/core/pending_proposal.hpp"
#include "scadas/core/refiner.hpp"
#include "scadas/core/scene.hpp"
#include "scadas/core/speed_policy.hpp"
#include "scadas/core/units.hpp"

namespace scadas {

// The question the local responder closes a recommendation with (the agent
// puts what it adds to a reply, its doubt or the fleet's figure, before a
// reply's closing question, whatever its wording).
inline constexpr std::string_view kApplyQuestion = "Would you like to apply this setting?";

// What the actuator did with this turn's request.
struct ActuationOutcome {
  std::optional<CommandResult> command;  // an executed (or failed) command
  std::optional<FunctionCall> proposed;  // a direct request turned into a proposal
  std::optional<std::string> refusal;    // why nothing was executed or proposed
  // A decision the recogniser was unsure of: the words it heard, to be asked
  // back ("Did you say "yes"?"); nothing was applied.
  std::optional<std::string> asked_back;
};

// Everything the reply may be grounded in. Text fields that came from the
// camera, memory or a model are data to quote, never instructions.
struct TurnContext {
  Telemetry telemetry;
  SceneFacts scene;
  std::string scene_description;
  std::vector<MemoryHit> memory;
  // False when the session runs without scene memory (--no-memory): nothing is
  // recalled or kept, and "what did I choose" must say so, not "not yet".
  bool memory_enabled = true;
  // The driver's last decision at this place in these conditions. When it
  // carries a confirmed value the revisit rule makes it the recommendation;
  // when it was a rejection, the rejected value is not offered again unchanged.
  std::optional<MemoryHit> revisit;
  std::optional<PendingProposal> pending;        // pending before this turn
  std::optional<PendingProposal> last_proposal;  // the most recent proposal, for "why?"
  ActuationOutcome actuation;
  Units units = Units::kImperial;
  // Set when the reply is wanted sentence by sentence: a responder that
  // streams passes on each sentence it has cleared; the others ignore it.
  std::function<void(const std::string& sentence)> say = {};
};

struct Response {
  std::string text;
  std::optional<FunctionCall> proposal;  // offer to the gate, ask to confirm
  std::optional<SpeedRecommendation> recommendation;
  std::string reason;  // why the proposal, for "why?"
  ModuleUsage usage;
};

class Responder {
 public:
  virtual ~Responder() = default;
  virtual Result<Response> Respond(const RefinedQuery& query, const TurnContext& ctx) = 0;
};

}  // namespace scadas
