#include "turn_notes.hpp"

namespace scadas {

// Copies a module's usage into the trace; a fallback becomes a note and a reason.
void Account(const char* module, const ModuleUsage& u, TurnTrace* tr) {
  ModuleTiming& m = tr->modules[module];
  m.calls += u.calls;
  m.tokens_in += u.tokens_in;
  m.tokens_out += u.tokens_out;
  if (u.fallback) {
    tr->fell_back = true;
    m.fallbacks += 1;
    tr->fallbacks.push_back({module, u.fallback->reason});
    tr->notes.push_back(std::string(module) + ": " + u.fallback->detail);
  }
}

namespace {

// What the driver is told about the model, one short line at most a turn:
// which part was done on board and why, by the module's typed reason. A
// reply the model wrote is not "answered on board" because the refiner fell
// back; a model set aside is not mentioned at all (it was said once).
std::string LineFor(const std::string& module, FallbackReason r) {
  const bool camera = module == "vision";
  const bool reading = module == "refiner" || module == "actuator";
  switch (r) {
    case FallbackReason::kSetAside:
      return "";
    case FallbackReason::kUnreachable:
      return "I can't reach the model right now, so I'm answering on board.";
    case FallbackReason::kNoTools:
      return "The model server can't call functions, so I apply changes on board.";
    case FallbackReason::kNoImages:
      return "The model server takes no images, so I read the camera on board.";
    case FallbackReason::kTooSlow:
      return camera    ? "The model was slow to read the camera, so I read it on board."
             : reading ? "The model was slow, so I worked out the request on board."
                       : "The model was slow to answer, so I'm answering on board.";
    case FallbackReason::kUnusable:
      return camera    ? "The model's view of the camera couldn't be used, so I read it on board."
             : reading ? "The model misread that, so I worked out the request on board."
                       : "The model's answer couldn't be used, so I'm answering on board.";
  }
  return "";
}

}  // namespace

std::string ModelLine(const TurnTrace& tr, const ModelHealth* model) {
  if (model && model->Report().set_aside_this_turn) return kSetAsideLine;
  std::string first, reply;
  for (const TurnTrace::Fallback& f : tr.fallbacks) {
    if (f.reason == FallbackReason::kUnreachable) return LineFor(f.module, f.reason);
    if (f.module == "responder") reply = LineFor(f.module, f.reason);
    if (first.empty()) first = LineFor(f.module, f.reason);
  }
  return reply.empty() ? first : reply;
}

}  // namespace scadas
