// Grammar rule for the following distance (see refiner_rules.hpp).
#include <cmath>
#include <string>

#include "refiner_rules.hpp"

namespace scadas::grammar {

bool FollowingDistance(const Text& t, const std::vector<SpokenNumber>& nums, Rule* r) {
  bool about_gap = t.HasAny({"distance",        "gap",          "following",     "tailgating",
                             "tailgate",        "room",         "space",         "back off",
                             "car ahead",       "car in front", "vehicle ahead", "vehicle in front",
                             "follow closer",   "closer",       "further back",  "farther back",
                             "headway",         "drop back",    "hang back",     "too close",
                             "follow so close", "follow a bit", "follow tighter"});
  if (!about_gap) return false;
  // "how far is the car ahead" / "what is my following distance" are questions.
  if (t.StartsWithAny({"what is", "how far", "how close", "tell me", "what gap", "which gap"}) &&
      !t.HasAny({"set", "change", "make"})) {
    r->intent = Intent::kQueryStatus;
    r->slots.topic = "gap";
    r->refined = "What is the following distance setting?";
    return true;
  }
  r->intent = Intent::kSetFollowingDistance;
  if (t.HasAny(
          {"maximum", "max", "farthest", "furthest", "longest", "largest", "biggest", "most"})) {
    r->slots.gap = 4;
  } else if (t.HasAny({"minimum", "min", "closest", "shortest", "smallest", "least", "tightest"})) {
    r->slots.gap = 1;
  } else if (!nums.empty()) {
    r->slots.gap = static_cast<int>(std::lround(nums.front().value));
  } else if (t.HasAny({"less", "closer", "shorter", "smaller", "reduce", "decrease", "tighten",
                       "tighter", "shrink", "lower", "close the gap", "too big", "too far",
                       "too much room"})) {
    r->slots.gap_delta = -1;
  } else {
    // "keep more distance", "give me more room", "back off", "stop tailgating".
    r->slots.gap_delta = +1;
  }
  if (r->slots.gap) {
    r->refined = "Set the following distance to " + std::to_string(*r->slots.gap) + ".";
  } else {
    r->refined = *r->slots.gap_delta > 0 ? "Increase the following distance by one step."
                                         : "Decrease the following distance by one step.";
  }
  return true;
}

}  // namespace scadas::grammar
