// MakeOpenAiBackend: the openai backend's four modules over one session,
// each wrapped in its fallback to the local backend.
#include <memory>
#include <string>
#include <utility>

#include "llm_actuator.hpp"
#include "llm_fallback.hpp"
#include "llm_refiner.hpp"
#include "llm_responder.hpp"
#include "llm_scene_analyzer.hpp"
#include "llm_session.hpp"
#include "scadas/backends/openai/llm_backend.hpp"
#include "scadas/backends/openai/prompt_library.hpp"

namespace scadas {
namespace {

using llm::FallbackActuator;
using llm::FallbackRefiner;
using llm::FallbackResponder;
using llm::FallbackSceneAnalyzer;
using llm::LlmActuator;
using llm::LlmRefiner;
using llm::LlmResponder;
using llm::LlmSceneAnalyzer;
using llm::LlmSession;

}  // namespace

Result<OpenAiBackend> MakeOpenAiBackend(const OpenAiBackendOptions& o,
                                        std::unique_ptr<LlmClient> client) {
  if (!o.local_modules) {
    return Status::InvalidArgument(
        "the openai backend needs the modules it falls back to (OpenAiBackendOptions::local_modules)");
  }
  auto session = std::make_shared<LlmSession>();
  Result<PromptLibrary> prompts = PromptLibrary::Load(o.prompts_dir);
  if (!prompts.ok()) return prompts.status();
  session->prompts = std::move(*prompts);
  for (const char* name :
       {"refiner.txt", "responder.txt", "actuator.txt", "vision.txt", "schemas.json"}) {
    if (Result<std::string> t = session->prompts.Get(name); !t.ok()) return t.status();
  }
  session->schemas =
      nlohmann::json::parse(session->prompts.Get("schemas.json").value(), nullptr, false);
  if (session->schemas.is_discarded())
    return Status::InvalidArgument("prompts/schemas.json is not valid JSON");
  session->builder = PromptBuilder(&session->counter, o.budget, o.history);
  session->units = o.units;
  session->image_detail = o.image_detail;
  if (!client) {
    if (!o.replay_dir.empty()) {
      Result<std::unique_ptr<LlmClient>> replay = MakeReplayLlmClient(o.replay_dir);
      if (!replay.ok()) return replay.status();
      client = std::move(*replay);
    } else {
      client = MakeHttpLlmClient(o.config);
    }
  }
  if (!o.record_dir.empty()) client = MakeRecordingLlmClient(std::move(client), o.record_dir);
  session->client = std::move(client);

  AgentModules local = o.local_modules(o.policy);
  OpenAiBackend b;
  b.modules.refiner = std::make_unique<FallbackRefiner>(
      std::make_unique<LlmRefiner>(session), std::move(local.refiner),
      o.refiner_use == OpenAiBackendOptions::RefinerUse::kAlways);
  b.modules.responder = std::make_unique<FallbackResponder>(
      session, std::make_unique<LlmResponder>(session, o.policy), std::move(local.responder));
  b.modules.actuator = std::make_unique<FallbackActuator>(
      session, std::make_unique<LlmActuator>(session), std::move(local.actuator));
  b.modules.backend = "openai";
  b.vision = std::make_unique<LlmSceneAnalyzer>(session);
  if (o.local_vision) {
    b.vision = std::make_unique<FallbackSceneAnalyzer>(session, std::move(b.vision),
                                                       o.local_vision());
  }
  b.prompt_log = session->prompt_log;
  return b;
}

}  // namespace scadas
