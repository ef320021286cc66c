// The local backend: deterministic, no network. Grammar refiner, templates
// over the speed policy, and the rule-based actuator.
#pragma once

#include <memory>
#include <string_view>

#include "scadas/core/actuator.hpp"
#include "scadas/core/agent_modules.hpp"
#include "scadas/core/refiner.hpp"
#include "scadas/core/responder.hpp"
#include "scadas/core/speed_policy.hpp"

namespace scadas {

// The deterministic grammar-based refiner.
std::unique_ptr<Refiner> MakeLocalRefiner();

// A cheap test, before refinement, of whether the utterance will need the
// camera ("what's a safe speed in this fog", "what do you see"): the agent then
// starts vision beside the refiner instead of after it.
bool LooksSceneRelated(std::string_view utterance);

// Templates grounded in the speed policy, telemetry and scene facts.
std::unique_ptr<Responder> MakeLocalResponder(SpeedPolicyParams params = {});

std::unique_ptr<Actuator> MakeLocalActuator();

// The three together; the responder recommends with `policy`.
AgentModules MakeLocalModules(const SpeedPolicyParams& policy = {});

}  // namespace scadas
