// The responder as a prompt: the model writes the reply (and a proposal)
// from the turn's data, held to the safe-speed policy and the guard, sentence
// by sentence as it streams.
//
// Private to scadas_backend_openai.
#pragma once

#include <memory>

#include "llm_session.hpp"
#include "scadas/core/responder.hpp"
#include "scadas/core/speed_policy.hpp"

namespace scadas::llm {

class LlmResponder final : public Responder {
 public:
  LlmResponder(std::shared_ptr<LlmSession> s, SpeedPolicyParams p) : s_(std::move(s)), policy_(p) {}

  Result<Response> Respond(const RefinedQuery& q, const TurnContext& c) override;

 private:
  std::shared_ptr<LlmSession> s_;
  SpeedPolicyParams policy_;
};

}  // namespace scadas::llm
