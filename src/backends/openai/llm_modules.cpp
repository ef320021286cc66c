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
#include "scadas/backends/openai/adequacy_guard.hpp"
#include "scadas/backends/openai/llm_backend.hpp"
#include "scadas/backends/openai/prompt_library.hpp"
#include "scadas/backends/openai/server_context.hpp"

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

// What a set-aside model is asked in the background: a state question as a
// turn asks it ("what is my set speed", set at 40), which it must answer
// within the turn deadline and doing its job as the local answer does. It
// holds the session weakly: the session owns the watch that runs it.
llm::ModelWatch::Probe MakeProbe(const std::shared_ptr<LlmSession>& session,
                                 const OpenAiBackendOptions& o) {
  std::weak_ptr<LlmSession> weak = session;
  std::shared_ptr<Responder> local(o.local_modules(o.policy).responder.release());
  std::shared_ptr<Refiner> grammar(o.local_modules(o.policy).refiner.release());
  const SpeedPolicyParams policy = o.policy;
  const double deadline_s = o.turn_deadline_s > 0 ? o.turn_deadline_s : 30;
  return [weak, local, grammar, policy, deadline_s](std::string* why) -> std::optional<bool> {
    std::shared_ptr<LlmSession> s = weak.lock();
    if (!s) return std::nullopt;
    Result<RefinedQuery> q = grammar->Refine("what is my set speed", {});
    if (!q.ok()) return false;
    TurnContext c;
    c.telemetry.valid = true;
    c.telemetry.speed_mph = 40;
    c.telemetry.set_speed_mph = 40;
    c.units = s->units;
    c.memory_enabled = false;
    LlmResponder model(s, policy);
    auto by = std::chrono::steady_clock::now() +
              std::chrono::duration_cast<std::chrono::steady_clock::duration>(
                  std::chrono::duration<double>(deadline_s));
    Result<Response> r = [&] {
      llm::DeadlineCall<Response> call;
      return call.Run([&](const llm::DeadlineCall<Response>::Say&) { return model.Respond(*q, c); },
                      by, by);
    }();
    Result<Response> l = local->Respond(*q, c);
    Status st = !r.ok() ? r.status() : l.ok() ? CheckReplyDoesItsJob(*q, c, *r, *l) : Status::Ok();
    if (!st.ok()) *why = "probe: " + st.message();
    return st.ok();
  };
}

}  // namespace

Result<OpenAiBackend> MakeOpenAiBackend(const OpenAiBackendOptions& o,
                                        std::unique_ptr<LlmClient> client) {
  if (!o.local_modules) {
    return Status::InvalidArgument(
        "the openai backend needs the modules it falls back to "
        "(OpenAiBackendOptions::local_modules)");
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
  session->config = o.config;
  session->watch = std::make_shared<llm::ModelWatch>(
      llm::ModelWatchOptions{o.turn_deadline_s, o.set_aside_after, o.reprobe_every_s});
  session->watch->SetProbe(MakeProbe(session, o));
  b.modules.model = session->watch;
  if (o.context_tokens > 0) {
    session->context_tokens = o.context_tokens;
    session->watch->SetContext(o.context_tokens, "setting");
  } else if (o.discover_context && o.replay_dir.empty()) {
    ContextSize cs = DiscoverContextSize(o.config);
    if (cs.tokens > 0) {
      session->context_tokens = cs.tokens;
      session->watch->SetContext(cs.tokens, cs.source);
      session->server_tokenizes = cs.source == "/props";  // llama.cpp counts at /tokenize
    }
  }
  b.modules.refiner = std::make_unique<FallbackRefiner>(
      session, std::make_unique<LlmRefiner>(session), std::move(local.refiner),
      o.refiner_use == OpenAiBackendOptions::RefinerUse::kAlways);
  b.modules.responder = std::make_unique<FallbackResponder>(
      session, std::make_unique<LlmResponder>(session, o.policy), std::move(local.responder));
  b.modules.actuator = std::make_unique<FallbackActuator>(
      session, std::make_unique<LlmActuator>(session), std::move(local.actuator));
  b.modules.backend = "openai";
  b.vision = std::make_unique<LlmSceneAnalyzer>(session);
  if (o.local_vision) {
    b.vision =
        std::make_unique<FallbackSceneAnalyzer>(session, std::move(b.vision), o.local_vision());
  }
  b.prompt_log = session->prompt_log;
  return b;
}

}  // namespace scadas
