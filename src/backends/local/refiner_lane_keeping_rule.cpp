// Grammar rule for lane keeping on or off (see refiner_rules.hpp).
#include "refiner_rules.hpp"

namespace scadas::grammar {

bool AboutLaneKeeping(const Text& t) {
  return t.HasAny({"lane keeping",      "lane keep",     "lane assist",    "lane keep assist",
                   "lane centering",    "lane centring", "lane departure", "lka",
                   "lane control",      "lane support",  "lane following", "steering assist",
                   "autosteer",         "lane thing",    "in my lane",     "in the lane",
                   "in lane",           "in your lane",  "hold the lane",  "holding the lane",
                   "between the lines", "centered",      "centred",        "steering for me",
                   "steer myself",      "let me steer",  "quit steering",  "of the steering",
                   "nudging the wheel"});
}

bool LaneKeeping(const Text& t, Rule* r) {
  if (!AboutLaneKeeping(t)) return false;
  // "let me steer myself", "stop keeping me in the lane": the driver takes the wheel back.
  const bool off =
      t.HasAny({"off", "disable", "deactivate", "turn off", "switch off", "shut off", "stop",
                "disengage", "no longer", "without", "no more", "get rid of", "do not want", "quit",
                "let go", "steer myself", "let me steer", "i will steer"});
  const bool on_explicit =
      t.HasAny({"turn on", "switch on", "enable", "activate", "engage", "back on", "resume"});
  // "keep me in my lane", "can I have lane assist": asking for the help.
  const bool on_soft = t.HasAny({"on", "start", "keep me", "keep us", "keep the car", "stay in",
                                 "help me", "hold the lane", "can i have", "i want", "make sure"});
  // An off word beats a soft on ("stop keeping me in the lane"), not an explicit one.
  if ((off && on_explicit) || (!off && !on_explicit && !on_soft)) {
    r->intent = Intent::kUnknown;
    r->refined = "Change lane keeping.";
    r->clarification = "Do you want lane keeping turned on or off?";
    return true;
  }
  const bool on = !off;
  r->intent = Intent::kSetLaneKeeping;
  r->slots.enabled = on;
  r->refined = on ? "Turn lane keeping on." : "Turn lane keeping off.";
  return true;
}

}  // namespace scadas::grammar
