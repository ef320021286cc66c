// Vision as a prompt: the camera frame sent as a base64 data URL, the
// model's SceneFacts read back and described in fixed words.
//
// Private to scadas_backend_openai.
#pragma once

#include <memory>
#include <string>

#include "llm_session.hpp"
#include "scadas/core/scene_analyzer.hpp"

namespace scadas::llm {

class LlmSceneAnalyzer final : public SceneAnalyzer {
 public:
  explicit LlmSceneAnalyzer(std::shared_ptr<LlmSession> s) : s_(std::move(s)) {}

  Result<SceneAnalysis> Analyze(const std::string& image) override;

 private:
  std::shared_ptr<LlmSession> s_;
};

}  // namespace scadas::llm
