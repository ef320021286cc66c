// ConfirmationGate: the one place a proposal waits for the driver's decision.
//
// Nothing actuates unless a pending proposal is taken from the gate. A
// proposal goes stale after a timeout or when the conditions it was made for
// change (weather, road type); a stale proposal is dropped and the driver is
// asked again instead of being acted on.
#pragma once

#include <optional>
#include <string>

#include "scadas/core/function_call.hpp"
#include "scadas/core/pending_proposal.hpp"
#include "scadas/core/scene.hpp"
#include "scadas/core/status.hpp"

namespace scadas {

class ConfirmationGate {
 public:
  explicit ConfirmationGate(double timeout_s = 60) : timeout_s_(timeout_s) {}

  // Replaces any earlier proposal: one pending proposal at a time.
  void Offer(PendingProposal p) { pending_ = std::move(p); }
  const PendingProposal* pending() const { return pending_ ? &*pending_ : nullptr; }

  // Hands the pending proposal over for execution when it is still fresh at
  // now_s under `scene`. Otherwise kFailedPrecondition with a message the
  // responder can say ("nothing pending", "expired", "conditions changed"),
  // and a stale proposal is dropped.
  Result<PendingProposal> Take(double now_s, const SceneFacts& scene);

  // The driver declined: the proposal is removed and returned.
  std::optional<PendingProposal> Withdraw();

  double timeout_s() const { return timeout_s_; }

 private:
  double timeout_s_;
  std::optional<PendingProposal> pending_;
};

}  // namespace scadas
