// AgentModules: the reasoning modules a backend gives the agent.
#pragma once

#include <memory>
#include <string>

#include "scadas/core/actuator.hpp"
#include "scadas/core/refiner.hpp"
#include "scadas/core/responder.hpp"

namespace scadas {

struct AgentModules {
  std::unique_ptr<Refiner> refiner;
  std::unique_ptr<Responder> responder;
  std::unique_ptr<Actuator> actuator;
  std::string backend = "local";
};

}  // namespace scadas
