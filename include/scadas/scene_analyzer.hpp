// SceneAnalyzer: a camera frame in, SceneFacts and a fixed-wording description out.
#pragma once

#include <memory>
#include <string>

#include "scadas/module_usage.hpp"
#include "scadas/scene.hpp"
#include "scadas/status.hpp"

namespace scadas {

struct SceneAnalysis {
  SceneFacts facts;
  double confidence = 0;     // 0..1: how sure the analyser is of the weather call
  std::string description;   // Describe(facts) for the local analyser
  ModuleUsage usage;
};

class SceneAnalyzer {
 public:
  virtual ~SceneAnalyzer() = default;
  // `image` holds encoded bytes (JPEG/PNG). Undecodable input is
  // kInvalidArgument; the analyser never crashes on odd images.
  virtual Result<SceneAnalysis> Analyze(const std::string& image) = 0;
};

}  // namespace scadas
