// The actuator as a prompt: the model picks at most one ADAS tool call for
// the request, validated against the car before it is proposed or executed.
//
// Private to scadas_backend_openai.
#pragma once

#include <memory>

#include "llm_session.hpp"
#include "scadas/core/actuator.hpp"

namespace scadas::llm {

class LlmActuator final : public Actuator {
 public:
  explicit LlmActuator(std::shared_ptr<LlmSession> s) : s_(std::move(s)) {}

  Result<ActuatorDecision> Decide(const RefinedQuery& q, const PendingProposal* pending,
                                  const Telemetry& t) override;

 private:
  std::shared_ptr<LlmSession> s_;
};

}  // namespace scadas::llm
