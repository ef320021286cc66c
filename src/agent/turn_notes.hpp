// What a turn records about its modules and tells the driver about the model:
// shared by the agent's stages (agent*.cpp), private to the agent.
#pragma once

#include <string>

#include "scadas/core/model_health.hpp"
#include "scadas/core/module_usage.hpp"
#include "scadas/core/turn_trace.hpp"

namespace scadas {

// Copies a module's usage into the trace; a fallback becomes a note and a reason.
void Account(const char* module, const ModuleUsage& u, TurnTrace* tr);

// Said once, on the turn that set the model aside (or the next one free).
inline constexpr const char* kSetAsideLine =
    "The model isn't answering well, so I'm answering on board for now.";

// The line for this turn's fallbacks so far ("" for none): the set-aside
// news when this turn set the model aside, else an unreachable server, else
// the responder's (the whole reply is on board), else the first module's.
std::string ModelLine(const TurnTrace& tr, const ModelHealth* model);

}  // namespace scadas
