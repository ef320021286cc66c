// The local refiner's grammar: the rules of refiner_rules.hpp in order.
//
// Rules are ordered from the most specific to the most general; the first
// that matches decides the intent.
#include <algorithm>

#include "refiner_rules.hpp"

namespace scadas::grammar {

Rule Classify(const Text& t, const RefinerContext& ctx) {
  Rule r;
  const auto nums = Numbers(t);
  const bool pending = ctx.pending_function.has_value();
  if (t.plain().empty()) {
    r.intent = Intent::kUnknown;
    r.refined = "";
    r.clarification = "Sorry, I didn't catch that. Could you say it again?";
    return r;
  }
  // A decision on the pending proposal comes first: "no make it 35" is a
  // modification, "nah leave it" a rejection, "sure do it" a confirmation.
  if (Modify(t, nums, ctx.pending_function, &r)) return r;
  if (pending && IsRejection(t)) {
    r.intent = Intent::kReject;
    r.refined = "Do not apply the pending proposal.";
    return r;
  }
  // Questions before commands: "what is my gap set to" asks, "why slower" asks why.
  if (Explain(t, &r)) return r;
  if (Audit(t, &r)) return r;
  if (SettingQuestion(t, &r)) return r;
  if (TableFunction(t, &r)) return r;
  if (LaneKeeping(t, &r)) return r;
  if (RecommendSpeed(t, nums, &r)) return r;
  if (FollowingDistance(t, nums, &r)) return r;
  if (QueryStatus(t, &r)) return r;
  if (AdjustSpeed(t, nums, &r)) return r;
  if (SetSpeed(t, nums, pending, &r)) return r;
  if (QueryScene(t, &r)) return r;
  if (IsRejection(t)) {
    r.intent = Intent::kReject;
    r.refined = "Do not apply the pending proposal.";
    return r;
  }
  // With nothing pending a "yes" must be the whole reply, not an "ok" in passing.
  if (IsConfirmation(t) && (pending || std::count(t.plain().begin(), t.plain().end(), ' ') < 3)) {
    r.intent = Intent::kConfirm;
    r.refined = "Apply the pending proposal.";
    return r;
  }
  r.intent = Intent::kUnknown;
  r.refined = t.plain();
  if (t.HasAny({"change it", "adjust it", "fix it", "turn it off", "turn it on", "switch it",
                "make it better", "do something", "change something", "set it", "more", "less",
                "turn it"})) {
    r.clarification = "Do you mean the speed, the following distance, or lane keeping?";
  } else {
    r.clarification =
        "I can recommend a speed, change the set speed or following distance, switch lane "
        "keeping, or describe the road. What would you like?";
    r.fell_through = true;
  }
  return r;
}

}  // namespace scadas::grammar
