// Token counting and the bounded-history prompt builder.
//
// Input per call never exceeds a module's token budget: the system prompt,
// the tool schemas, the pinned state and the current request always go in;
// then the newest turns verbatim; older turns are folded into a one-line
// summary or dropped. The paper's prompts grew with every turn; these stay
// flat once the budget is reached. HistoryMode::kUnbounded reproduces the
// paper's growth for comparison.
#pragma once

#include <map>
#include <nlohmann/json_fwd.hpp>
#include <string>
#include <string_view>
#include <vector>

namespace scadas {

// Estimates tokens the way OpenAI's o200k tokenizer splits text: words with
// their leading space, digits in groups of three, punctuation runs, newlines;
// plus the chat format's fixed costs (3 per message, 3 to prime the reply)
// and images by detail (85 tokens at "low"). Exact on the OpenAI reference
// examples of shared/realdata; tool schemas within about 10%. Reconcile()
// folds in the server's reported usage so later estimates track the model.
class TokenCounter {
 public:
  int CountText(std::string_view text) const;
  int CountMessages(const nlohmann::json& messages) const;
  int CountTools(const nlohmann::json& tools) const;
  // Estimated prompt tokens of a request, corrected by what the server reported.
  int Estimate(const nlohmann::json& messages, const nlohmann::json& tools) const;
  // Feed back the server's prompt_tokens for a request we estimated.
  void Reconcile(int estimated, int reported);
  // The same at once, unsmoothed: for a count the server gave with an error
  // (a prompt that did not fit), where the next estimate must be right.
  void Rescale(int estimated, int reported);
  double correction() const { return correction_; }

 private:
  double correction_ = 1.0;
};

struct ConversationTurn {
  std::string driver;  // what the driver said
  std::string agent;   // what the agent answered
  std::string action;  // "set_speed 40 ok", "proposed set_speed 35", "rejected", ""
};

enum class HistoryMode { kBounded, kUnbounded };

struct PromptBudget {
  int refiner = 800;
  int vision = 600;
  int responder = 1000;
  int actuator = 800;
  int ForModule(const std::string& module) const;
};

struct PromptStats {
  int estimated_tokens = 0;
  int turns_verbatim = 0;
  int turns_summarised = 0;
  int turns_dropped = 0;
};

class PromptBuilder {
 public:
  PromptBuilder(const TokenCounter* counter, PromptBudget budget, HistoryMode mode)
      : counter_(counter), budget_(budget), mode_(mode) {}

  // Messages for one call: [system, (summary), history..., user]. The system
  // text already carries the pinned state; `user` is the request's content
  // (a string, or a content array with an image).
  // `limit` (> 0) lowers the module's budget: what the server's context
  // leaves beside the reply.
  nlohmann::json Build(const std::string& module, const std::string& system,
                       const std::vector<ConversationTurn>& history, const nlohmann::json& user,
                       const nlohmann::json& tools, PromptStats* stats, int limit = 0) const;

  HistoryMode mode() const { return mode_; }
  int budget(const std::string& module) const { return budget_.ForModule(module); }

 private:
  const TokenCounter* counter_;
  PromptBudget budget_;
  HistoryMode mode_;
};

// The one-line summary older turns fold into, e.g. "Earlier in this drive (12
// turns): 5 speed requests; you confirmed set_speed 40, rejected set_speed 45."
std::string SummariseTurns(const std::vector<ConversationTurn>& turns);

}  // namespace scadas
