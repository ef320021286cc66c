// The fallback to the local backend: each model-backed module wrapped over
// the local one, whose answer is the floor the model's is held to and what
// the driver gets when the model's cannot be used, comes too late (the turn
// deadline, see model_watch.hpp), or the model is set aside.
//
// Private to scadas_backend_openai.
#pragma once

#include <memory>
#include <mutex>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "deadline_call.hpp"
#include "llm_session.hpp"
#include "scadas/core/actuator.hpp"
#include "scadas/core/refiner.hpp"
#include "scadas/core/responder.hpp"
#include "scadas/core/scene_analyzer.hpp"

namespace scadas::llm {

class FallbackRefiner final : public Refiner {
 public:
  FallbackRefiner(std::shared_ptr<LlmSession> s, std::unique_ptr<Refiner> p,
                  std::unique_ptr<Refiner> f, bool ask_when_sure)
      : s_(std::move(s)), p_(std::move(p)), f_(std::move(f)), ask_when_sure_(ask_when_sure) {}
  Result<RefinedQuery> Refine(std::string_view u, const RefinerContext& c) override;

 private:
  std::shared_ptr<LlmSession> s_;
  std::unique_ptr<Refiner> p_, f_;
  bool ask_when_sure_;
  DeadlineCall<RefinedQuery> call_;  // last: ends (joins) before p_ goes
};

class FallbackResponder final : public Responder {
 public:
  FallbackResponder(std::shared_ptr<LlmSession> s, std::unique_ptr<Responder> p,
                    std::unique_ptr<Responder> f)
      : s_(std::move(s)), p_(std::move(p)), f_(std::move(f)) {}
  Result<Response> Respond(const RefinedQuery& q, const TurnContext& c) override;

 private:
  std::shared_ptr<LlmSession> s_;
  std::unique_ptr<Responder> p_, f_;
  DeadlineCall<Response> call_;
};

class FallbackActuator final : public Actuator {
 public:
  FallbackActuator(std::shared_ptr<LlmSession> s, std::unique_ptr<Actuator> p,
                   std::unique_ptr<Actuator> f)
      : s_(std::move(s)), p_(std::move(p)), f_(std::move(f)) {}
  Result<ActuatorDecision> Decide(const RefinedQuery& q, const PendingProposal* pending,
                                  const Telemetry& t) override;

 private:
  std::shared_ptr<LlmSession> s_;
  std::unique_ptr<Actuator> p_, f_;
  DeadlineCall<ActuatorDecision> call_;
};

// Vision with the local analyser beneath: a reply that cannot be used or
// comes too late is read on board this turn; a server that takes no images,
// from now on. A reading that came after the turn gave up on it is kept for
// TakeLateReadings (the belief of the turns after).
class FallbackSceneAnalyzer final : public SceneAnalyzer {
 public:
  FallbackSceneAnalyzer(std::shared_ptr<LlmSession> s, std::unique_ptr<SceneAnalyzer> p,
                        std::unique_ptr<SceneAnalyzer> f)
      : s_(std::move(s)), p_(std::move(p)), f_(std::move(f)) {}
  Result<SceneAnalysis> Analyze(const std::string& image) override;
  std::vector<LateReading> TakeLateReadings() override;

 private:
  std::shared_ptr<LlmSession> s_;
  std::unique_ptr<SceneAnalyzer> p_, f_;
  std::mutex local_mu_;  // one local analyser, one frame at a time
  std::mutex late_mu_;
  std::vector<LateReading> late_;
  DeadlineCall<SceneAnalysis> call_;
};

}  // namespace scadas::llm
