#include "scadas/agent/confirmation_gate.hpp"

namespace scadas {

Result<PendingProposal> ConfirmationGate::Take(double now_s, const SceneFacts& scene) {
  if (!pending_) return Status::FailedPrecondition("there is nothing waiting for confirmation");
  if (now_s - pending_->created_s > timeout_s_) {
    pending_.reset();
    return Status::FailedPrecondition("that proposal has expired");
  }
  // Unknown now means "no new information", not a change.
  const SceneFacts& then = pending_->scene;
  bool weather_changed = scene.weather != Weather::kUnknown && then.weather != Weather::kUnknown &&
                         scene.weather != then.weather;
  bool road_changed = scene.road_type != RoadType::kUnknown &&
                      then.road_type != RoadType::kUnknown && scene.road_type != then.road_type;
  if (weather_changed || road_changed) {
    pending_.reset();
    return Status::FailedPrecondition("the conditions changed since I proposed it");
  }
  PendingProposal p = std::move(*pending_);
  pending_.reset();
  return p;
}

std::optional<PendingProposal> ConfirmationGate::Withdraw() {
  std::optional<PendingProposal> p = std::move(pending_);
  pending_.reset();
  return p;
}

}  // namespace scadas
