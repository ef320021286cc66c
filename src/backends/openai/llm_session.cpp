// The openai backend's shared session (see llm_session.hpp).
#include "llm_session.hpp"

#include <algorithm>
#include <cstdlib>
#include <regex>

#include "deadline_call.hpp"
#include "scadas/backends/openai/server_context.hpp"

namespace scadas::llm {
namespace {

thread_local std::shared_ptr<const std::atomic<bool>> current_cancel;

// "n_prompt_tokens 2182" as ServerError quotes llama.cpp's context error; 0 if none.
int PromptTokensFromError(const std::string& message) {
  static const std::regex kPrompt(R"(n_prompt_tokens (\d+))");
  std::smatch m;
  return std::regex_search(message, m, kPrompt) ? std::atoi(m[1].str().c_str()) : 0;
}

}  // namespace

std::shared_ptr<const std::atomic<bool>> CurrentCancel() { return current_cancel; }

namespace detail {
void SetCurrentCancel(std::shared_ptr<const std::atomic<bool>> c) { current_cancel = std::move(c); }
}  // namespace detail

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
  Result<ChatResponse> r = Status::Internal("not called");
  for (int attempt = 0;; ++attempt) {
    if (Status fit = Fit(&req, system, user, &stats); !fit.ok()) return fit;
    req.cancel = CurrentCancel();
    r = client->Complete(req);
    usage->calls += 1;
    // A server that names its context in a context-length error: fitted to
    // it from now on, and this prompt built again once.
    if (r.ok() || attempt > 0 || r.status().code() != Status::Code::kInvalidArgument) break;
    const int named = ContextFromError(r.status().message());
    if (named <= 0) break;
    if (named != context_tokens.load()) {
      context_tokens = named;
      watch->SetContext(named, "error");
      server_tokenizes = true;  // tried at the next count; off again if it has no /tokenize
    }
    // The server's count of this prompt, when the error gives it, corrects
    // the estimate at once.
    if (const int counted = PromptTokensFromError(r.status().message()); counted > 0) {
      std::lock_guard<std::mutex> lock(mu);
      counter.Rescale(stats.estimated_tokens, counted);
    }
  }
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

namespace {

// Room kept beside the messages for the chat template's own tokens.
constexpr int kTemplateTokens = 32;

std::string TextOf(const nlohmann::json& messages, const nlohmann::json& tools) {
  std::string text;
  for (const auto& m : messages) {
    if (!m.contains("content")) continue;
    if (m["content"].is_string()) text += m["content"].get<std::string>() + "\n";
    if (m["content"].is_array()) {
      for (const auto& part : m["content"]) {
        if (part.value("type", "") == "text") text += part.value("text", "") + "\n";
      }
    }
  }
  if (!tools.is_null()) text += tools.dump();
  return text;
}

}  // namespace

int LlmSession::Count(const nlohmann::json& messages, const nlohmann::json& tools, int estimate) {
  if (!server_tokenizes) return estimate;
  std::optional<int> n = ServerTokenCount(config, TextOf(messages, tools));
  if (!n) {
    server_tokenizes = false;  // it has no /tokenize after all
    return estimate;
  }
  // The chat template's tokens per message, and images as the estimate counts them.
  return *n + 4 * static_cast<int>(messages.size());
}

Status LlmSession::Fit(ChatRequest* req, const std::string& system, const nlohmann::json& user,
                       PromptStats* stats) {
  const int context = context_tokens.load();
  const int room = context - req->max_tokens - kTemplateTokens;
  int limit = context > 0 ? std::min(room, builder.budget(req->module)) : 0;
  for (int pass = 0; pass < 4; ++pass) {
    {
      std::lock_guard<std::mutex> lock(mu);
      if (pass == 0 && req->module != "refiner" && req->module != "vision") FoldUsageReports();
      req->messages = builder.Build(req->module, system, history, user, req->tools, stats, limit);
    }
    if (context <= 0) break;
    const int estimated = stats->estimated_tokens;
    const int counted = Count(req->messages, req->tools, estimated);
    if (counted != estimated) {
      std::lock_guard<std::mutex> lock(mu);
      counter.Reconcile(estimated, counted);
    }
    stats->estimated_tokens = counted;
    if (counted <= room) break;
    // A little over: the reply's room may give up to 2/5 of itself (the
    // replies are far shorter than max_tokens).
    const int reply_room = context - counted - kTemplateTokens;
    if (reply_room >= req->max_tokens * 3 / 5) {
      req->max_tokens = reply_room;
      break;
    }
    if (pass == 3 || limit <= 0 || stats->turns_verbatim + stats->turns_summarised == 0) {
      return Status::OutOfRange(req->module + ": the prompt is " + std::to_string(counted) +
                                " tokens, more than the server's context of " +
                                std::to_string(context) + " leaves beside the reply");
    }
    // Counted by the server, the estimate was short: ask for as much less
    // history as the excess is, in the estimate's units, and a little more.
    const long long excess = static_cast<long long>(counted - room) * estimated / counted;
    limit = std::min(limit, estimated) - std::max(static_cast<int>(excess) + 8, estimated / 10);
  }
  std::lock_guard<std::mutex> lock(mu);
  prompt_log->push_back(*stats);
  return Status::Ok();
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
