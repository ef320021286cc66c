// What the openai backend's modules share: the session (client, prompts,
// token counter, history, what the server turned out not to take), and the
// readings of a model reply every module needs.
//
// Private to scadas_backend_openai.
#pragma once

#include <atomic>
#include <chrono>
#include <memory>
#include <mutex>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "model_watch.hpp"
#include "scadas/backends/openai/llm_backend.hpp"
#include "scadas/backends/openai/prompt_library.hpp"

namespace scadas::llm {

// What the modules share: the client, prompts, token counter, history.
struct LlmSession {
  std::unique_ptr<LlmClient> client;
  PromptLibrary prompts;
  nlohmann::json schemas;
  TokenCounter counter;
  PromptBuilder builder{&counter, {}, HistoryMode::kBounded};
  Units units = Units::kImperial;
  std::string image_detail = "low";
  std::mutex mu;  // history, counter and log; vision may run beside the refiner
  std::vector<ConversationTurn> history;
  // Usage reports not yet folded into the token counter's correction. A
  // refiner and a vision call of one turn run side by side and finish in
  // either order; folded as they came, the correction (and so what the
  // bounded history keeps) would differ from run to run, and a recording
  // would miss its own requests on replay. So they are folded only where no
  // call is in flight (when the actuator or responder builds its prompt),
  // in module order.
  struct UsageReport {
    std::string module;
    int estimated = 0;
    int reported = 0;
  };
  std::vector<UsageReport> unreconciled;
  std::shared_ptr<std::vector<PromptStats>> prompt_log =
      std::make_shared<std::vector<PromptStats>>();
  static constexpr std::chrono::seconds kRetryServerAfter{30};
  std::chrono::steady_clock::time_point down_until{};
  std::string down_reason;
  // What the server turned out not to take (HTTP errors saying so): the
  // module then answers on board without asking, said once.
  std::atomic<bool> no_tools{false};
  std::atomic<bool> no_images{false};
  // The server's context size (0: not known): each prompt is fitted to it
  // with room for the reply. Where the server counts tokens (/tokenize), a
  // prompt near the limit is counted by it; `config` is how to ask.
  std::atomic<int> context_tokens{0};
  std::atomic<bool> server_tokenizes{false};
  LlmConfig config;
  // The turn deadline and the model's standing (never null once built).
  std::shared_ptr<ModelWatch> watch = std::make_shared<ModelWatch>(ModelWatchOptions{});

  std::string Template(const std::string& name) { return prompts.Get(name).value(); }

  // Builds the messages inside the budget, calls the model, accounts usage.
  Result<ChatResponse> Call(ChatRequest req, const std::string& system, const nlohmann::json& user,
                            ModuleUsage* usage);

  // Requires mu.
  void FoldUsageReports();
  // Builds req's messages inside the module's budget and the server's
  // context (with room for req->max_tokens); kOutOfRange when even the
  // parts that always go in do not fit.
  Status Fit(ChatRequest* req, const std::string& system, const nlohmann::json& user,
             PromptStats* stats);
  // The prompt's tokens as the server counts them where it can, else `estimate`.
  int Count(const nlohmann::json& messages, const nlohmann::json& tools, int estimate);
};

// The JSON object inside a model's text: models sometimes wrap it in ```json
// fences or a sentence, so take the outermost braces.
Result<nlohmann::json> JsonObjectIn(const std::string& text, const char* module);

// A call as the prompts and messages show it: "set_speed {"speed":55}".
std::string CallText(const FunctionCall& c);

// The conversation the prompts carry: every turn, whoever answered it (a
// turn the local backend answered after a model failure is history too, or
// the model's next prompt would miss what the driver was told).
void RememberTurn(LlmSession* s, const RefinedQuery& q, const ActuationOutcome& a,
                  const Response& out);

}  // namespace scadas::llm
