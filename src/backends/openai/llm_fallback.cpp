// The fallback wrappers (see llm_fallback.hpp).
#include "llm_fallback.hpp"

#include <spdlog/spdlog.h>

#include <atomic>

#include "scadas/backends/openai/adequacy_guard.hpp"

namespace scadas::llm {
namespace {

std::string FallbackWhy(const Status& s) {
  if (s.code() == Status::Code::kUnavailable)
    return "the model server is unavailable (" + s.message() + ")";
  if (s.code() == Status::Code::kUnimplemented) return s.message();
  return "the model's answer could not be used (" + s.message() + ")";
}

// Runs `primary` and `local` (cheap and deterministic: the floor a model's
// answer is held to). The model's answer stands when it came and `adequate`
// passes it against the local one; otherwise the local answer is used, and
// its usage carries what the model call cost and why it was not used.
template <typename T, typename Primary, typename Local, typename Adequate>
Result<T> WithFallback(const char* module, Primary primary, Local local, Adequate adequate) {
  Result<T> r = primary();
  Result<T> l = local();
  Status why = !r.ok() ? r.status() : l.ok() ? adequate(*r, *l) : Status::Ok();
  if (why.ok()) return r;
  spdlog::warn("{} fell back to local: {}", module, why.message());
  if (!l.ok()) return r.ok() ? r : l;
  ModuleUsage spent = r.ok() ? r->usage : ModuleUsage{};
  if (!r.ok()) spent.calls = 1;
  l->usage = spent;
  l->usage.fallback = FallbackWhy(why);
  return l;
}

// Marks the session when `r` says the server lacks a capability, so the
// module stops asking (the first fallback's note says so, later turns are
// answered on board in silence).
template <typename T>
Result<T> NotingLack(Result<T> r, std::atomic<bool>* lacks, const std::string& from_now_on) {
  if (r.ok() || r.status().code() != Status::Code::kUnimplemented) return r;
  lacks->store(true);
  return Status::Unimplemented(r.status().message() + "; " + from_now_on);
}

}  // namespace

Result<RefinedQuery> FallbackRefiner::Refine(std::string_view u, const RefinerContext& c) {
  if (!ask_when_sure_) {
    Result<RefinedQuery> grammar = f_->Refine(u, c);
    if (grammar.ok() && grammar->metadata.intent != Intent::kUnknown) return grammar;
  }
  return WithFallback<RefinedQuery>(
      "refiner", [&] { return p_->Refine(u, c); }, [&] { return f_->Refine(u, c); },
      CheckRefinement);
}

Result<Response> FallbackResponder::Respond(const RefinedQuery& q, const TurnContext& c) {
  Result<Response> r = WithFallback<Response>(
      "responder", [&] { return p_->Respond(q, c); }, [&] { return f_->Respond(q, c); },
      [&](const Response& model, const Response& local) {
        return CheckReplyDoesItsJob(q, c, model, local);
      });
  // What the driver heard, whoever wrote it, is the history the next
  // prompt carries.
  if (r.ok()) RememberTurn(s_.get(), q, c.actuation, *r);
  return r;
}

Result<ActuatorDecision> FallbackActuator::Decide(const RefinedQuery& q,
                                                  const PendingProposal* pending,
                                                  const Telemetry& t) {
  if (s_->no_tools) return f_->Decide(q, pending, t);
  return WithFallback<ActuatorDecision>(
      "actuator",
      [&] {
        return NotingLack(p_->Decide(q, pending, t), &s_->no_tools,
                          "the actuator decides on board from now on");
      },
      [&] { return f_->Decide(q, pending, t); }, CheckDecision);
}

Result<SceneAnalysis> FallbackSceneAnalyzer::Analyze(const std::string& image) {
  if (s_->no_images) {
    std::lock_guard<std::mutex> lock(local_mu_);
    return f_->Analyze(image);
  }
  Result<SceneAnalysis> r = NotingLack(p_->Analyze(image), &s_->no_images,
                                       "the local analyser reads the camera from now on");
  if (r.ok()) return r;
  spdlog::warn("vision fell back to local: {}", r.status().message());
  std::lock_guard<std::mutex> lock(local_mu_);
  Result<SceneAnalysis> l = f_->Analyze(image);
  if (!l.ok()) return r;
  l->usage.calls = 1;
  l->usage.fallback = FallbackWhy(r.status());
  return l;
}

}  // namespace scadas::llm
