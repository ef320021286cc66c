// The openai backend's shared session (see llm_session.hpp).
#include "llm_session.hpp"

#include <algorithm>

namespace scadas::llm {

Result<ChatResponse> LlmSession::Call(ChatRequest req, const std::string& system,
                                      const nlohmann::json& user, ModuleUsage* usage) {
  // After an unreachable server, do not make every module of every turn wait
  // through its retries: answer locally for a while, then try again.
  auto now = std::chrono::steady_clock::now();
  {
    std::lock_guard<std::mutex> lock(mu);
    if (now < down_until) {
      return Status::Unavailable("it did not answer a moment ago: " + down_reason);
    }
  }
  PromptStats stats;
  {
    std::lock_guard<std::mutex> lock(mu);
    if (req.module != "refiner" && req.module != "vision") FoldUsageReports();
    req.messages = builder.Build(req.module, system, history, user, req.tools, &stats);
    prompt_log->push_back(stats);
  }
  Result<ChatResponse> r = client->Complete(req);
  usage->calls += 1;
  if (!r.ok()) {
    if (r.status().code() == Status::Code::kUnavailable) {
      std::lock_guard<std::mutex> lock(mu);
      down_until = std::chrono::steady_clock::now() + kRetryServerAfter;
      down_reason = r.status().message();
    }
    return r;
  }
  int in = r->usage.prompt_tokens > 0 ? r->usage.prompt_tokens : stats.estimated_tokens;
  usage->tokens_in += in;
  // A server that sends no usage (some local ones): count the reply ourselves.
  usage->tokens_out += r->usage.completion_tokens > 0
                           ? r->usage.completion_tokens
                           : counter.CountText(r->content) + (r->tool_calls.empty() ? 0 : 10);
  if (r->usage.prompt_tokens > 0) {
    std::lock_guard<std::mutex> lock(mu);
    unreconciled.push_back({req.module, stats.estimated_tokens, r->usage.prompt_tokens});
  }
  return r;
}

void LlmSession::FoldUsageReports() {
  std::stable_sort(unreconciled.begin(), unreconciled.end(),
                   [](const UsageReport& a, const UsageReport& b) { return a.module < b.module; });
  for (const UsageReport& u : unreconciled) counter.Reconcile(u.estimated, u.reported);
  unreconciled.clear();
}

Result<nlohmann::json> JsonObjectIn(const std::string& text, const char* module) {
  size_t open = text.find('{');
  size_t close = text.rfind('}');
  if (open == std::string::npos || close == std::string::npos || close < open) {
    return Status::InvalidArgument(std::string(module) +
                                   ": the model's reply holds no JSON object");
  }
  auto j = nlohmann::json::parse(text.substr(open, close - open + 1), nullptr, false);
  if (j.is_discarded() || !j.is_object()) {
    return Status::InvalidArgument(std::string(module) + ": the model's reply is not valid JSON");
  }
  return j;
}

std::string CallText(const FunctionCall& c) { return c.name + " " + c.arguments.dump(); }

void RememberTurn(LlmSession* s, const RefinedQuery& q, const ActuationOutcome& a,
                  const Response& out) {
  std::lock_guard<std::mutex> lock(s->mu);
  std::string action = a.command ? CallText(a.command->call) + (a.command->ok ? " ok" : " failed")
                       : out.proposal ? "proposed " + CallText(*out.proposal)
                       : q.metadata.intent == Intent::kReject ? "rejected the proposal"
                                                              : "";
  s->history.push_back({q.utterance, out.text, action});
}

}  // namespace scadas::llm
