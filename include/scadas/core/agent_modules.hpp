// AgentModules: the reasoning modules a backend gives the agent; and
// ReasoningBackend, those with the scene analyser the same backend brings.
#pragma once

#include <memory>
#include <string>

#include "scadas/core/actuator.hpp"
#include "scadas/core/model_health.hpp"
#include "scadas/core/refiner.hpp"
#include "scadas/core/responder.hpp"
#include "scadas/core/scene_analyzer.hpp"

namespace scadas {

struct AgentModules {
  std::unique_ptr<Refiner> refiner;
  std::unique_ptr<Responder> responder;
  std::unique_ptr<Actuator> actuator;
  std::string backend = "local";
  // The model's health and the turn deadline (null: no model, the local backend).
  std::shared_ptr<ModelHealth> model;
};

// What --backend selects: the modules the agent owns, and the scene analyser
// it borrows (kept beside them so one owner holds both).
struct ReasoningBackend {
  AgentModules modules;
  std::unique_ptr<SceneAnalyzer> vision;  // may be null: no camera analysis
};

}  // namespace scadas
