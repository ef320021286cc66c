// The adequacy guard: a model's answer is used only when it does the turn's
// job at least as well as the local backend's would.
//
// The form checks (JSON, schema, policy bound) let through replies that are
// well-formed and useless ("It's a spect.", no proposal). These checks hold
// each module's output against what the turn needs, with the local module's
// answer to the same turn as the floor:
//  - refiner: its intent agrees with the local grammar whenever the grammar
//    is sure (it is not kUnknown), and so does a speed the grammar heard;
//  - actuator: when the local rules would act on the request, the model acts
//    the same way (the same call executed or proposed);
//  - responder: a recommendation comes with a proposal (when the local one
//    makes one), keeps the driver's own choice at this place, and its value
//    is said; a confirmation says the applied value; a question about state
//    carries the state's value; any reply is in the session's language and
//    units, not empty, not truncated, not a quote of the prompt.
// A failed check is a Status naming what was missing; the caller answers
// that part with the local module's output and says so.
#pragma once

#include <string>
#include <string_view>
#include <vector>

#include "scadas/core/actuator.hpp"
#include "scadas/core/refiner.hpp"
#include "scadas/core/responder.hpp"
#include "scadas/core/status.hpp"

namespace scadas {

// `model` and `grammar` refine the same utterance in the same context.
Status CheckRefinement(const RefinedQuery& model, const RefinedQuery& grammar);

// `model` and `local` decide the same refined query.
Status CheckDecision(const ActuatorDecision& model, const ActuatorDecision& local);

// What the reply's text is checked against besides the turn: the
// instructions the model was given (a reply that repeats them is a quote of
// the prompt) and how the completion ended ("length": cut off).
struct ReplyText {
  std::string text;
  std::string instructions;  // the system prompt's own wording, without the data
  std::string finish_reason;
};

// The checks any reply must pass, whatever the turn.
Status CheckReplyText(const ReplyText& reply, const RefinedQuery& q, Units units);

// The checks of what the turn needs. `local` is the local responder's answer
// to the same query and context.
Status CheckReplyDoesItsJob(const RefinedQuery& q, const TurnContext& c, const Response& model,
                            const Response& local);

// What one sentence of a reply may say, known before the reply is complete:
// a sentence is cleared by these alone, so it can be spoken while the rest
// of the reply is still arriving.
struct SpokenLimits {
  double max_recommend_mph = 0;  // the policy's bound (the driver's own choice here included)
  // Speeds the turn knows as facts (the limit, the car's speed and set speed,
  // what was applied or proposed): said as facts, they may exceed the bound.
  std::vector<double> facts_mph;
  bool applied = false;  // a command ran and succeeded this turn
  Units units = Units::kImperial;
};
SpokenLimits LimitsFor(const TurnContext& c, double max_recommend_mph);

// A sentence is refused when it speaks the wrong units, recommends a speed
// above the bound (a number above it that is not a fact, or any number above
// it next to "recommend", "suggest", "safe", ...), or claims a change
// ("has been set", "applied") on a turn that changed nothing.
Status CheckSentence(std::string_view sentence, const SpokenLimits& limits);

}  // namespace scadas
