#include "scadas/backends/local/local_modules.hpp"

namespace scadas {

AgentModules MakeLocalModules(const SpeedPolicyParams& policy) {
  AgentModules m;
  m.refiner = MakeLocalRefiner();
  m.responder = MakeLocalResponder(policy);
  m.actuator = MakeLocalActuator();
  m.backend = "local";
  return m;
}

}  // namespace scadas
