// Grammar rules for a decision on the pending proposal: reject, confirm,
// modify (see refiner_rules.hpp).
#include <cmath>
#include <string>

#include "refiner_rules.hpp"
#include "scadas/core/adas_functions.hpp"
#include "scadas/core/function_call.hpp"

namespace scadas::grammar {

bool IsRejection(const Text& t) {
  if (t.StartsWithAny({"no",         "nah",       "nope",         "cancel",        "never mind",
                       "nevermind",  "forget it", "leave it",     "do not",        "not now",
                       "not really", "no thanks", "no thank you", "negative",      "skip it",
                       "hold off",   "keep it",   "stop",         "not right now", "let us not"})) {
    // "stop tailgating", "keep more distance", "keep lane assist on" are requests.
    if (t.HasAny({"distance", "gap", "tailgating", "lane", "room", "space"})) return false;
    return true;
  }
  return t.HasAny({"leave it", "leave it as it is", "leave it as is", "keep it as is",
                   "keep it the same", "i will pass", "pass on that", "do not change",
                   "do not do it", "do not apply", "not necessary", "no need", "rather not",
                   "do not bother", "dont bother", "i am fine", "let us not"});
}

bool IsConfirmation(const Text& t) {
  if (t.plain() == "do") return true;  // "please do" once the filler is gone
  return t.HasAny({"yes",
                   "yeah",
                   "yep",
                   "yup",
                   "yea",
                   "sure",
                   "ok",
                   "okay",
                   "alright",
                   "all right",
                   "do it",
                   "go ahead",
                   "go for it",
                   "please do",
                   "sounds good",
                   "apply",
                   "apply it",
                   "confirm",
                   "confirmed",
                   "affirmative",
                   "that works",
                   "let us do it",
                   "let us do that",
                   "fine",
                   "correct",
                   "make it so",
                   "perfect",
                   "great",
                   "absolutely",
                   "definitely",
                   "of course",
                   "why not",
                   "agreed",
                   "i agree",
                   "works for me",
                   "sounds right",
                   "set it",
                   "accept",
                   "good idea",
                   "please"});
}

namespace {

// Whether the function `name` has a number a driver can change ("make it 3"):
// lane keeping's on/off and a table function's choices have none.
bool TakesNumber(const std::string& name) {
  const AdasFunctionSpec* f = FindAdasFunction(name);
  if (f == nullptr) return true;  // an unknown name: read the number as a speed, as always
  for (const AdasArgument& a : f->arguments) {
    if (a.type == "number" || a.type == "integer") return true;
  }
  return false;
}

}  // namespace

bool Modify(const Text& t, const std::vector<SpokenNumber>& nums,
            const std::optional<std::string>& pending, Rule* r) {
  if (!pending || nums.empty() || NamesSomethingElse(t)) return false;
  // "set the gap to 3" while a speed awaits a decision is a new request.
  const std::optional<AdasFunction> fn = ParseAdasFunction(*pending);
  bool names_gap = t.HasAny({"distance", "gap", "following", "lane"});
  bool names_speed = t.HasAny({"speed", "mph", "kmh", "miles", "km", "lane"});
  if ((fn == AdasFunction::kSetSpeed && names_gap) ||
      (fn == AdasFunction::kSetFollowingDistance && names_speed) || !TakesNumber(*pending)) {
    return false;
  }
  bool change_word = t.HasAny({"instead",     "make it",
                               "how about",   "what about",
                               "actually",    "rather",
                               "go with",     "let us do",
                               "let us go",   "can we do",
                               "could we do", "change it to",
                               "set it to",   "i would prefer",
                               "i prefer",    "prefer",
                               "only",        "just",
                               "try",         "do",
                               "no",          "nah",
                               "but",         "maybe",
                               "i want",      "i would like",
                               "better",      "say",
                               "like",        "around",
                               "about",       "lower",
                               "higher",      "slower",
                               "faster",      "bit",
                               "little",      "touch"}) ||
                     t.plain() == std::to_string(std::lround(nums.front().value)) ||
                     nums.front().unit.size() > 0;
  if (!change_word) return false;
  // "5 more", "take 10 off" while a speed awaits a decision: a step, not a new value.
  if (fn == AdasFunction::kSetSpeed) {
    const NumberRole role = RoleOfNumber(t);
    if (role == NumberRole::kStepUp || role == NumberRole::kStepDown || role == NumberRole::kStep)
      return false;
  }
  r->intent = Intent::kModify;
  if (fn == AdasFunction::kSetFollowingDistance) {
    r->slots.gap = static_cast<int>(std::lround(nums.front().value));
    r->refined = "Change the proposal to following distance " + std::to_string(*r->slots.gap) + ".";
  } else {
    SpokenNumber n = nums.front();
    if (n.unit.empty() && SaysKmh(t)) n.unit = "km/h";
    r->slots.speed = n.mph();
    if (!n.unit.empty()) r->slots.unit = n.unit;
    r->refined = "Change the proposal to " + Mph(*r->slots.speed) + ".";
  }
  return true;
}

}  // namespace scadas::grammar
