#include "scadas/agent.hpp"

#include <spdlog/spdlog.h>

#include <chrono>
#include <future>

namespace scadas {
namespace {

class Stopwatch {
 public:
  Stopwatch() : start_(std::chrono::steady_clock::now()) {}
  double ms() const {
    return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start_)
        .count();
  }

 private:
  std::chrono::steady_clock::time_point start_;
};

// Copies a module's usage into the trace; a fallback becomes a note.
void Account(const char* module, const ModuleUsage& u, TurnTrace* tr) {
  ModuleTiming& m = tr->modules[module];
  m.calls += u.calls;
  m.tokens_in += u.tokens_in;
  m.tokens_out += u.tokens_out;
  if (u.fallback) {
    tr->fell_back = true;
    tr->notes.push_back(std::string(module) + ": " + *u.fallback);
  }
}

}  // namespace

AgentModules MakeLocalModules() {
  AgentModules m;
  m.refiner = MakeLocalRefiner();
  m.responder = MakeLocalResponder();
  m.actuator = MakeLocalActuator();
  m.backend = "local";
  return m;
}

Agent::Agent(AgentModules modules, Vehicle* vehicle, SceneAnalyzer* vision, AgentOptions options)
    : modules_(std::move(modules)),
      vehicle_(vehicle),
      vision_(vision),
      options_(options),
      gate_(options.proposal_timeout_s) {}

void Agent::ReadScene(const TurnInput& in, const Metadata& m, EarlyVision* early, TurnTrace* tr) {
  if (in.scene) {
    scene_ = *in.scene;
    scene_description_ = Describe(scene_);
    scene_source_ = "replay";
    return;
  }
  if (!m.vision_required) return;
  std::optional<std::string> frame = in.frame ? in.frame : vehicle_->LatestFrameJpeg();
  if (!frame) return;
  if (vision_ == nullptr) {
    tr->notes.push_back("a camera frame was given but no scene analyser is configured");
    return;
  }
  Stopwatch sw;
  Result<SceneAnalysis> a = Status::Internal("vision did not run");
  if (early->future.valid()) {
    a = early->future.get();  // started beside the refiner
    tr->modules["vision"].ms = early->ms;
  } else {
    a = vision_->Analyze(*frame);
    tr->modules["vision"].ms = sw.ms();
  }
  if (!a.ok()) {
    tr->notes.push_back("vision: " + a.status().message());
    return;
  }
  Account("vision", a->usage, tr);
  scene_ = a->facts;
  scene_description_ = a->description.empty() ? Describe(scene_) : a->description;
  scene_source_ = "vision";
}

ActuationOutcome Agent::Actuate(const RefinedQuery& q, const Telemetry& t, TurnTrace* tr) {
  ActuationOutcome out;
  Stopwatch sw;
  Result<ActuatorDecision> d = modules_.actuator->Decide(q, gate_.pending(), t);
  tr->modules["actuator"].ms = sw.ms();
  if (d.ok()) Account("actuator", d->usage, tr);
  if (!d.ok()) {
    out.refusal = "the actuator failed: " + d.status().message();
    tr->notes.push_back(*out.refusal);
    return out;
  }
  if (d->execute) {
    // The gate, not the actuator, decides whether anything may run.
    Result<PendingProposal> taken = gate_.Take(t.time_s, scene_);
    if (!taken.ok()) {
      out.refusal = taken.status().message();
      return out;
    }
    const FunctionCall& call = *d->execute;
    bool same_function = call.name == taken->call.name;
    bool unchanged = call == taken->call;
    if (!same_function || (q.metadata.intent == Intent::kConfirm && !unchanged)) {
      out.refusal = "that is not what I proposed";
      tr->notes.push_back("refused " + call.name + ": it does not match the pending proposal");
      gate_.Offer(std::move(*taken));
      return out;
    }
    if (Status s = ValidateFunctionCall(call, t); !s.ok()) {
      out.refusal = s.message();
      tr->notes.push_back("refused " + call.name + ": " + s.message());
      gate_.Offer(std::move(*taken));  // the original proposal still stands
      return out;
    }
    out.command = vehicle_->Apply(call);
    return out;
  }
  if (d->propose) {
    if (Status s = ValidateFunctionCall(*d->propose, t); !s.ok()) {
      out.refusal = s.message();
      tr->notes.push_back("refused proposal " + d->propose->name + ": " + s.message());
      return out;
    }
    out.proposed = d->propose;
    return out;
  }
  out.refusal = d->refusal;
  return out;
}

TurnTrace Agent::RunTurn(const TurnInput& in) {
  TurnTrace tr;
  tr.turn = ++turn_;
  tr.utterance = in.utterance;
  tr.backend = modules_.backend;

  Result<Telemetry> telemetry = vehicle_->ReadTelemetry();
  Telemetry t;
  if (telemetry.ok()) {
    t = *telemetry;
  } else {
    t.valid = false;
    tr.notes.push_back("telemetry: " + telemetry.status().message());
  }

  // Vision beside refinement when the words already say the camera is needed
  // (the paper ran them one after the other).
  EarlyVision early;
  std::optional<std::string> frame = in.frame ? in.frame : std::nullopt;
  if (!in.scene && vision_ != nullptr && LooksSceneRelated(in.utterance)) {
    if (!frame) frame = vehicle_->LatestFrameJpeg();
    if (frame) {
      early.future = std::async(std::launch::async, [this, &early, img = *frame] {
        Stopwatch vsw;
        Result<SceneAnalysis> a = vision_->Analyze(img);
        early.ms = vsw.ms();
        return a;
      });
    }
  }

  RefinerContext rctx;
  if (gate_.pending()) rctx.pending_function = gate_.pending()->call.name;
  rctx.metric_units = options_.units == Units::kMetric;
  Stopwatch sw;
  Result<RefinedQuery> refined = modules_.refiner->Refine(in.utterance, rctx);
  tr.modules["refiner"].ms = sw.ms();
  RefinedQuery q;
  if (refined.ok()) {
    q = std::move(*refined);
    Account("refiner", q.usage, &tr);
  } else {
    q.utterance = in.utterance;
    q.metadata.clarification = "Sorry, I couldn't process that: " + refined.status().message();
    tr.notes.push_back("refiner: " + refined.status().message());
  }
  tr.refined = q.refined;
  tr.metadata = q.metadata;
  tr.service = ServiceType(q.metadata);

  ReadScene(in, q.metadata, &early, &tr);
  if (early.future.valid()) early.future.wait();  // started for nothing: the refiner said no

  TurnContext ctx;
  ctx.telemetry = t;
  ctx.scene = scene_;
  ctx.scene_description = scene_description_;
  if (gate_.pending()) ctx.pending = *gate_.pending();
  ctx.last_proposal = last_proposal_;
  ctx.units = options_.units;
  if (q.metadata.actuation_required) {
    if (!t.valid) {
      ctx.actuation.refusal = "I can't reach the car right now";
    } else {
      ctx.actuation = Actuate(q, t, &tr);
    }
  }
  if (q.metadata.intent == Intent::kReject) gate_.Withdraw();

  sw = Stopwatch();
  Result<Response> response = modules_.responder->Respond(q, ctx);
  tr.modules["responder"].ms = sw.ms();
  if (!response.ok()) {
    tr.response = "Sorry, I couldn't put an answer together: " + response.status().message();
    tr.notes.push_back("responder: " + response.status().message());
  } else {
    Account("responder", response->usage, &tr);
    tr.response = response->text;
    if (response->proposal) {
      // The guard sees every proposal, whichever backend wrote it.
      if (Status s = ValidateFunctionCall(*response->proposal, t); s.ok()) {
        PendingProposal p{*response->proposal, t.time_s, scene_, t, response->reason, std::nullopt};
        last_proposal_ = p;
        gate_.Offer(std::move(p));
        tr.proposal = response->proposal;
      } else {
        tr.notes.push_back("dropped proposal: " + s.message());
      }
    }
  }
  if (tr.fell_back) {
    bool unreachable = false;
    for (const auto& n : tr.notes) unreachable |= n.find("server is unavailable") != std::string::npos;
    tr.response = std::string(unreachable ? "I can't reach the model right now, so I'm answering on board. "
                                          : "The model's answer couldn't be used, so I'm answering on board. ") +
                  tr.response;
  }
  tr.command = ctx.actuation.command;
  tr.telemetry = t;
  if (!scene_.Empty()) tr.scene = scene_;
  tr.scene_description = scene_.Empty() ? "" : scene_description_;
  tr.scene_source = scene_source_;
  if (tr.command) {
    spdlog::info("turn {}: {} -> {}", tr.turn, tr.command->call.name, tr.command->ok ? "ok" : tr.command->error);
  }
  vehicle_->AdvanceBetweenTurns();
  return tr;
}

}  // namespace scadas
