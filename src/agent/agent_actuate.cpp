// The agent's gate-and-actuate stage: a decision on the pending proposal is
// checked against the driver's own words, taken from the gate, validated in
// the scene and only then applied to the car.
#include <cmath>
#include <cstdio>

#include "scadas/agent/agent.hpp"
#include "turn_notes.hpp"

namespace scadas {
namespace {

// What a pressed Confirm asks to execute: the pending call itself, which the
// gate and the guard then check like any other.
ActuatorDecision PressedConfirm(const PendingProposal* pending) {
  ActuatorDecision d;
  if (pending)
    d.execute = pending->call;
  else
    d.refusal = "there is nothing waiting for confirmation";
  return d;
}

std::string FormatConfidence(double confidence) {
  char text[16];
  std::snprintf(text, sizeof text, "%.2f", confidence);
  return text;
}

}  // namespace

double HeardConfidenceNeeded(Intent intent, const AgentOptions& options) {
  switch (intent) {
    case Intent::kConfirm:
    case Intent::kModify:
      return options.min_decision_confidence;
    case Intent::kSetSpeed:
    case Intent::kAdjustSpeed:
    case Intent::kSetFollowingDistance:
    case Intent::kSetLaneKeeping:
    case Intent::kCallFunction:
      return options.min_request_confidence;
    default:
      return 0;
  }
}

ActuationOutcome Agent::GateAndActuate(const RefinedQuery& q, bool pressed, const Telemetry& t,
                                       TurnTrace* tr) {
  ActuationOutcome out;
  if (q.metadata.actuation_required) {
    if (!t.valid) {
      out.refusal = "I can't reach the car right now";
    } else {
      out = Actuate(q, pressed, t, tr);
    }
  }
  if (q.metadata.intent == Intent::kReject) {
    std::optional<PendingProposal> withdrawn = gate_.Withdraw();
    if (withdrawn) RecordDecision(*withdrawn, Intent::kReject, std::nullopt, tr);
  }
  return out;
}

Status Agent::CheckHeardDecision(const RefinedQuery& q, const FunctionCall& call) {
  const Status unsure = Status::FailedPrecondition(
      "I'm not sure that was a yes (say yes to apply it, or no to leave it)");
  if (gate_.pending() == nullptr) return Status::Ok();  // the gate refuses it anyway
  RefinerContext ctx;
  ctx.pending_function = gate_.pending()->call.name;
  ctx.metric_units = options_.units == Units::kMetric;
  Result<RefinedQuery> heard = grammar_->Refine(q.utterance, ctx);
  if (!heard.ok()) return unsure;
  const Metadata& m = heard->metadata;
  if (m.intent == Intent::kConfirm) {
    if (call == gate_.pending()->call) return Status::Ok();
    return Status::FailedPrecondition("that is not what I proposed");
  }
  if (m.intent != Intent::kModify || call.name != gate_.pending()->call.name) return unsure;
  const nlohmann::json& a = call.arguments;
  if (std::optional<double> speed = SpeedArgument(call);
      speed && m.slots.speed && std::abs(*speed - *m.slots.speed) <= 0.5) {
    return Status::Ok();
  }
  if (call.Is(AdasFunction::kSetFollowingDistance) && m.slots.gap && a.contains("gap") &&
      a["gap"].is_number() && a["gap"].get<double>() == *m.slots.gap) {
    return Status::Ok();
  }
  return Status::FailedPrecondition("that is not the value you asked for");
}

ActuationOutcome Agent::Actuate(const RefinedQuery& q, bool pressed, const Telemetry& t,
                                TurnTrace* tr) {
  ActuationOutcome out;
  Stopwatch sw(*options_.clock);
  Result<ActuatorDecision> d =
      pressed ? PressedConfirm(gate_.pending()) : modules_.actuator->Decide(q, gate_.pending(), t);
  if (!pressed) tr->modules["actuator"].ms = sw.ms();
  if (d.ok()) Account("actuator", d->usage, tr);
  if (!d.ok()) {
    out.refusal = "the actuator failed: " + d.status().message();
    tr->notes.push_back(*out.refusal);
    return out;
  }
  // Words the recogniser was unsure of are asked back before they change
  // anything: a decision is never applied (the proposal stays pending), a
  // request never proposed (a misheard number would be read back as asked).
  const std::optional<FunctionCall>& acting = d->execute ? d->execute : d->propose;
  const double needed = HeardConfidenceNeeded(q.metadata.intent, options_);
  if (acting && !pressed && tr->heard_confidence && *tr->heard_confidence < needed) {
    out.asked_back = q.utterance;
    out.refusal = "I'm not sure I heard \"" + q.utterance + "\"";
    tr->notes.push_back("asked back " + acting->name + ": heard with confidence " +
                        FormatConfidence(*tr->heard_confidence));
    return out;
  }
  if (d->execute) {
    if (Status s = pressed ? Status::Ok() : CheckHeardDecision(q, *d->execute); !s.ok()) {
      out.refusal = s.message();
      tr->notes.push_back("refused " + d->execute->name + ": " + s.message());
      return out;
    }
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
    if (Status s = ValidateInScene(call, t, scene_); !s.ok()) {
      out.refusal = s.message();
      tr->notes.push_back("refused " + call.name + ": " + s.message());
      gate_.Offer(std::move(*taken));  // the original proposal still stands
      return out;
    }
    out.command = vehicle_->Apply(call);
    RecordDecision(*taken, q.metadata.intent, call, tr);
    if (options_.memory != nullptr) {
      if (Status s = options_.memory->RecordCommand(taken->memory_id, *out.command); !s.ok()) {
        NoteUnsaved(s, tr);
      }
    }
    return out;
  }
  if (d->propose) {
    if (Status s = ValidateInScene(*d->propose, t, scene_); !s.ok()) {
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

}  // namespace scadas
