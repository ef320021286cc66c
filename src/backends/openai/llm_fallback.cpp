// The fallback wrappers (see llm_fallback.hpp).
#include "llm_fallback.hpp"

#include <spdlog/spdlog.h>

#include <atomic>
#include <optional>

#include "scadas/backends/openai/adequacy_guard.hpp"

namespace scadas::llm {
namespace {

using Say = std::function<void(const std::string&)>;

// Why the model's answer was not used, as the agent switches on it.
ModuleFallback Why(const Status& s, FallbackReason lack) {
  switch (s.code()) {
    case Status::Code::kUnavailable:
      return {FallbackReason::kUnreachable,
              "the model server is unavailable (" + s.message() + ")"};
    case Status::Code::kDeadlineExceeded:
      return {FallbackReason::kTooSlow, "the model was too slow: " + s.message()};
    case Status::Code::kUnimplemented:
      return {lack, s.message()};
    default:
      return {FallbackReason::kUnusable,
              "the model's answer could not be used (" + s.message() + ")"};
  }
}

// A model that fails, is too slow or answers uselessly counts against it; a
// server that lacks a capability does not (that is said once, and the module
// stops asking).
bool CountsAgainst(FallbackReason r) {
  return r == FallbackReason::kUnreachable || r == FallbackReason::kTooSlow ||
         r == FallbackReason::kUnusable;
}

// The local module's answer, carrying what the model cost and why it answered.
template <typename T, typename Local>
Result<T> OnBoard(Local local, ModuleFallback why, ModuleUsage spent = {}) {
  Result<T> l = local();
  if (!l.ok()) return l;
  l->usage = spent;
  l->usage.fallback = std::move(why);
  return l;
}

// Runs `primary` (the model, asked only while it is in use and there is
// time left) and `local` (cheap and deterministic: the floor a model's
// answer is held to). The model's answer stands when it came and `adequate`
// passes it against the local one; otherwise the local answer is used, and
// its usage carries what the model call cost and why it was not used.
template <typename T, typename Primary, typename Local, typename Adequate>
Result<T> WithFallback(ModelWatch& w, const char* module, SteadyTime by, Primary primary,
                       Local local, Adequate adequate,
                       FallbackReason lack = FallbackReason::kUnusable) {
  if (w.set_aside()) {
    return OnBoard<T>(local, {FallbackReason::kSetAside,
                              "the model is set aside; answered on board without asking it"});
  }
  if (std::chrono::steady_clock::now() >= by) {
    // Not the model's fault: the modules before it used the turn's time.
    return OnBoard<T>(local,
                      {FallbackReason::kTooSlow, "no time was left in the turn to ask the model"});
  }
  Result<T> r = primary();
  Result<T> l = local();
  Status why = !r.ok() ? r.status() : l.ok() ? adequate(*r, *l) : Status::Ok();
  if (why.ok()) {
    w.Good();
    return r;
  }
  ModuleFallback f = Why(why, lack);
  if (CountsAgainst(f.reason)) w.Bad(std::string(module) + ": " + f.detail);
  spdlog::warn("{} fell back to local: {}", module, why.message());
  if (!l.ok()) return r.ok() ? r : l;
  ModuleUsage spent = r.ok() ? r->usage : ModuleUsage{};
  if (!r.ok()) spent.calls = 1;
  l->usage = spent;
  l->usage.fallback = std::move(f);
  return l;
}

// The model's call: inline outside a turn's deadline (tests, tools that call
// a module directly), else on the module's worker until `by`.
template <typename T>
Result<T> Ask(DeadlineCall<T>& dc, ModelWatch& w, SteadyTime by,
              std::function<Result<T>(const Say&)> call, Say say = nullptr,
              std::function<void(Result<T>)> on_late = nullptr) {
  if (by == SteadyTime::max()) return call(say);
  return dc.Run(std::move(call), by, w.TailBy(), std::move(say), std::move(on_late));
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
  ModelWatch& w = *s_->watch;
  const SteadyTime by = w.AnswerBy("refiner");
  const std::string words(u);
  return WithFallback<RefinedQuery>(
      w, "refiner", by,
      [&] {
        return Ask<RefinedQuery>(call_, w, by,
                                 [this, words, c](const Say&) { return p_->Refine(words, c); });
      },
      [&] { return f_->Refine(u, c); }, CheckRefinement);
}

Result<Response> FallbackResponder::Respond(const RefinedQuery& q, const TurnContext& c) {
  ModelWatch& w = *s_->watch;
  const SteadyTime by = w.AnswerBy("responder");
  Result<Response> r = WithFallback<Response>(
      w, "responder", by,
      [&] {
        // The worker streams through the deadline's gate, never straight to
        // the driver: once the turn answers on board, a late sentence is dropped.
        return Ask<Response>(
            call_, w, by,
            [this, q, c](const Say& say) {
              TurnContext mine = c;
              if (c.say) mine.say = say;
              return p_->Respond(q, mine);
            },
            c.say);
      },
      [&] { return f_->Respond(q, c); },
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
  ModelWatch& w = *s_->watch;
  const SteadyTime by = w.AnswerBy("actuator");
  std::optional<PendingProposal> held;
  if (pending) held = *pending;
  return WithFallback<ActuatorDecision>(
      w, "actuator", by,
      [&] {
        return Ask<ActuatorDecision>(call_, w, by, [this, q, held, t](const Say&) {
          return NotingLack(p_->Decide(q, held ? &*held : nullptr, t), &s_->no_tools,
                            "the actuator decides on board from now on");
        });
      },
      [&] { return f_->Decide(q, pending, t); }, CheckDecision, FallbackReason::kNoTools);
}

Result<SceneAnalysis> FallbackSceneAnalyzer::Analyze(const std::string& image) {
  auto local = [&]() -> Result<SceneAnalysis> {
    std::lock_guard<std::mutex> lock(local_mu_);
    return f_->Analyze(image);
  };
  if (s_->no_images) return local();
  ModelWatch& w = *s_->watch;
  const SteadyTime by = w.AnswerBy("vision");
  // A reading the turn gave up on is still a reading of this frame.
  auto keep_late = [this, image](Result<SceneAnalysis> late) {
    if (!late.ok()) return;
    std::lock_guard<std::mutex> lock(late_mu_);
    late_.push_back({image, std::move(*late)});
  };
  // The local analyser reads only when the model's reading is not used
  // (it costs milliseconds a frame, not microseconds).
  if (w.set_aside()) {
    return OnBoard<SceneAnalysis>(
        local,
        {FallbackReason::kSetAside, "the model is set aside; read on board without asking it"});
  }
  if (std::chrono::steady_clock::now() >= by) {
    return OnBoard<SceneAnalysis>(
        local, {FallbackReason::kTooSlow, "no time was left in the turn to ask the model"});
  }
  Result<SceneAnalysis> r = Ask<SceneAnalysis>(
      call_, w, by,
      [this, image](const Say&) {
        return NotingLack(p_->Analyze(image), &s_->no_images,
                          "the local analyser reads the camera from now on");
      },
      nullptr, keep_late);
  if (r.ok()) {
    w.Good();
    return r;
  }
  ModuleFallback f = Why(r.status(), FallbackReason::kNoImages);
  if (CountsAgainst(f.reason)) w.Bad("vision: " + f.detail);
  spdlog::warn("vision fell back to local: {}", r.status().message());
  Result<SceneAnalysis> l = local();
  if (!l.ok()) return r;
  l->usage.calls = 1;
  l->usage.fallback = std::move(f);
  return l;
}

std::vector<SceneAnalyzer::LateReading> FallbackSceneAnalyzer::TakeLateReadings() {
  std::lock_guard<std::mutex> lock(late_mu_);
  std::vector<LateReading> out;
  out.swap(late_);
  return out;
}

}  // namespace scadas::llm
