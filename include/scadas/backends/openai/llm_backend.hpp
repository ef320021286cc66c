// The `openai` backend: Refiner, Responder, Actuator and SceneAnalyzer as
// prompts to an OpenAI-compatible Chat Completions endpoint.
//
// Every module's output passes the same validation as the local backend's;
// a malformed reply, an unknown function, out-of-range arguments or a
// recommendation above the speed policy is refused and logged, and that
// module's work falls back to the local backend (ModuleUsage::fallback says
// why, the reply says so). The modules share one conversation history, kept
// inside the token budget by the PromptBuilder.
#pragma once

#include <functional>
#include <memory>
#include <string>

#include "scadas/backends/openai/llm_client.hpp"
#include "scadas/backends/openai/prompt_builder.hpp"
#include "scadas/core/agent_modules.hpp"
#include "scadas/core/scene_analyzer.hpp"
#include "scadas/core/speed_policy.hpp"

namespace scadas {

struct OpenAiBackendOptions {
  LlmConfig config;
  HistoryMode history = HistoryMode::kBounded;
  PromptBudget budget;
  std::string prompts_dir;  // overrides the embedded prompts/ when set
  std::string record_dir;   // save every request/response here when set
  std::string replay_dir;   // answer from a recording instead of the network when set
  Units units = Units::kImperial;
  std::string image_detail = "low";  // "low" (85 tokens, fast) or "high"
  // The speed policy that bounds the model's recommendations (and answers
  // when the responder falls back to the local backend).
  SpeedPolicyParams policy;
  // Makes the analyser vision falls back to when the model's reading cannot
  // be used or the server takes no images (the local one, from scadas_vision,
  // which this library does not link); unset: no camera fallback.
  std::function<std::unique_ptr<SceneAnalyzer>()> local_vision;
  // Makes the modules a refused or failed model answer falls back to, with
  // the policy above (the local backend's MakeLocalModules, which this
  // library does not link). Required.
  std::function<AgentModules(const SpeedPolicyParams&)> local_modules;
  // Whether the refiner asks the model on every turn (the paper's chain) or
  // only when the local grammar is not sure of the request. The guard holds
  // the model to a sure grammar anyway, so asking it then only costs time:
  // a call's first token and its whole JSON before the reply can start.
  enum class RefinerUse { kAlways, kWhenGrammarUnsure };
  RefinerUse refiner_use = RefinerUse::kAlways;
  // The turn deadline (`--turn-deadline`): the driver hears the start of an
  // answer within this many seconds of finishing speaking; a module whose
  // model has not answered by then is answered on board. 0: no deadline.
  double turn_deadline_s = 2.0;
  // A model that fails or is too slow on this many turns in a row is set
  // aside, and probed every `reprobe_every_s` until it answers well again.
  int set_aside_after = 3;
  double reprobe_every_s = 5;
  // The server's context size in tokens (`--context-tokens`); 0: ask the
  // server (llama.cpp's /props, Ollama's /api/show), else learn it from a
  // context-length error.
  int context_tokens = 0;
  // Ask the server for its context size when the backend is made (the
  // command line does; a test double that counts its requests need not).
  bool discover_context = false;
};

// The modules' model health (the turn deadline, the set-aside state) is
// modules.model.
struct OpenAiBackend : ReasoningBackend {
  // Per-call prompt sizes, newest last (for the token evaluation).
  std::shared_ptr<const std::vector<PromptStats>> prompt_log;
};

// `client` replaces the HTTP/record/replay client (tests); null builds it
// from the options.
Result<OpenAiBackend> MakeOpenAiBackend(const OpenAiBackendOptions& options,
                                        std::unique_ptr<LlmClient> client = nullptr);

// Encodes bytes as base64 (for image data URIs).
std::string Base64Encode(const std::string& bytes);

}  // namespace scadas
