// Grammar rules for speed: a recommendation asked for, a change by a step,
// a new set speed (see refiner_rules.hpp).
#include <cmath>
#include <regex>
#include <string>

#include "refiner_rules.hpp"

namespace scadas::grammar {
namespace {

constexpr double kDefaultSpeedStepMph = 5;

// "can I do 70 here", "would 55 be ok", "is it safe to go 65": a speed said
// in a question is asked about, not asked for.
bool AsksAboutASpeed(const Text& t, const std::vector<SpokenNumber>& nums) {
  if (nums.empty()) return false;
  if (t.StartsWithAny({"can i get", "can i have", "could i get", "could i have"})) return false;
  return t.StartsWithAny({"can i", "could i", "should i", "would", "is it", "is", "will"}) &&
         (t.StartsWithAny({"can i", "could i", "should i"}) ||
          t.HasAny({"ok", "okay", "safe", "fine", "alright", "too fast", "too slow", "too much",
                    "allowed", "legal", "good"}));
}

}  // namespace

bool RecommendSpeed(const Text& t, const std::vector<SpokenNumber>& nums, Rule* r) {
  static const std::regex kGoodSpeed(
      R"( (good|safe|right|sensible|reasonable|appropriate|ideal|recommended|best|proper|suitable|safer|comfortable|optimal|decent|ok|okay) speed )");
  bool asks = t.HasAny({"recommend",
                        "recommendation",
                        "suggest",
                        "suggestion",
                        "advise",
                        "advice",
                        "how fast should",
                        "how fast can",
                        "how fast do you",
                        "how fast would",
                        "what speed should",
                        "what speed do you",
                        "what speed would",
                        "what speed is",
                        "what speed can",
                        "which speed",
                        "should i slow down",
                        "should i speed up",
                        "should i go faster",
                        "should i go slower",
                        "am i going too fast",
                        "am i driving too fast",
                        "am i too fast",
                        "is it safe to go faster",
                        "too fast for",
                        "what should my speed be",
                        "what should i set",
                        "what should i drive",
                        "how quickly should",
                        "is my speed",
                        "is this speed",
                        "is this a safe",
                        "speed is safe",
                        "safe to drive at",
                        "what would you set",
                        "too fast",
                        "too slow",
                        "how quick should",
                        "what pace",
                        "pick a speed",
                        "what speed i should",
                        "makes sense",
                        "any tips",
                        "tips on",
                        "i should slow down",
                        "i should speed up",
                        "i should go",
                        "should i be going",
                        "am i ok at",
                        "am i okay at",
                        "am i alright at",
                        "am i fine at"}) ||
              t.Matches(kGoodSpeed) || AsksAboutASpeed(t, nums);
  bool about_speed = t.HasAny({"speed", "fast", "slow", "quickly", "quick", "mph", "kmh", "drive",
                               "go", "set", "faster", "slower", "this road", "here", "pace"}) ||
                     !nums.empty();
  if (!asks || !about_speed) return false;
  r->intent = Intent::kRecommendSpeed;
  r->refined = t.HasAny({"weather", "rain", "fog", "conditions", "visibility"})
                   ? "What speed is safe in these conditions?"
                   : "What speed is safe for this road?";
  return true;
}

NumberRole RoleOfNumber(const Text& t) {
  static const std::regex kUpBefore(
      R"( (add|add on|plus|another|extra|up it|up the speed|bump it up|go up|put) \d)");
  static const std::regex kDownBefore(
      R"( (minus|subtract|come down|drop|knock off|take off|ease off|take it down|knock it down) \d)");
  static const std::regex kAfter(
      R"( \d+(?:\.\d+)? (?:mph |kmh |km |miles |clicks )?(less|lower|slower|more|higher|faster|quicker|off|on) )");
  static const std::regex kBy(R"( by \d)");
  static const std::regex kTarget(
      R"( (to|at|say|like|around|about|maybe|roughly|more like|make it) \d)");
  std::smatch m;
  if (std::regex_search(t.padded(), m, kAfter)) {
    const std::string w = m[1].str();
    // "60 on the cruise" is a target; "put 5 on" a step.
    if (w == "on" && !t.StartsWithAny({"put", "add"})) return NumberRole::kNone;
    return (w == "less" || w == "lower" || w == "slower" || w == "off") ? NumberRole::kStepDown
                                                                        : NumberRole::kStepUp;
  }
  if (std::regex_search(t.padded(), kUpBefore)) return NumberRole::kStepUp;
  if (std::regex_search(t.padded(), kDownBefore)) return NumberRole::kStepDown;
  if (std::regex_search(t.padded(), kBy)) return NumberRole::kStep;
  if (std::regex_search(t.padded(), kTarget)) return NumberRole::kTarget;
  return NumberRole::kNone;
}

bool AdjustSpeed(const Text& t, const std::vector<SpokenNumber>& nums, Rule* r) {
  if (t.HasAny({"distance", "gap", "following"}) || NamesSomethingElse(t)) return false;
  const NumberRole role = nums.empty() ? NumberRole::kNone : RoleOfNumber(t);
  bool down =
      role == NumberRole::kStepDown ||
      t.HasAny({"slow down",    "slower",        "slow it down", "reduce",     "lower",
                "decrease",     "drop",          "decelerate",   "ease off",   "bring it down",
                "take it down", "knock it down", "turn it down", "less speed", "brake",
                "dial it back", "back it down",  "go down",      "come down",  "back it off"}) ||
      t.StartsWith("slow");
  bool up =
      role == NumberRole::kStepUp ||
      t.HasAny({"speed up", "speed it up", "faster", "increase", "raise", "bump", "accelerate",
                "pick up the pace", "quicker", "bring it up", "up it", "turn it up", "more speed",
                "go up", "crank it up", "step it up", "push it", "up the speed"});
  if (role == NumberRole::kStepUp) down = false;
  if (role == NumberRole::kStepDown) up = false;
  if (down == up) return false;
  // An absolute target said with the verb: "lower it to 40", "a bit lower,
  // say 30" is a set_speed, not a change by that value.
  if (role == NumberRole::kTarget) {
    r->intent = Intent::kSetSpeed;
    SpokenNumber n = nums.front();
    if (n.unit.empty() && SaysKmh(t)) n.unit = "km/h";
    r->slots.speed = n.mph();
    if (!n.unit.empty()) r->slots.unit = n.unit;
    r->refined = "Set the speed to " + Mph(*r->slots.speed) + ".";
    return true;
  }
  double step = kDefaultSpeedStepMph;
  if (!nums.empty()) {
    SpokenNumber n = nums.front();
    if (n.unit.empty() && SaysKmh(t)) n.unit = "km/h";
    step = n.mph();
    if (!n.unit.empty()) r->slots.unit = n.unit;
  } else if (t.HasAny({"a lot", "much", "way", "significantly", "lots"})) {
    step = 2 * kDefaultSpeedStepMph;
  }
  r->intent = Intent::kAdjustSpeed;
  r->slots.delta = down ? -step : step;
  r->refined = std::string(down ? "Reduce" : "Increase") + " the speed by " + Mph(step) + ".";
  return true;
}

bool SetSpeed(const Text& t, const std::vector<SpokenNumber>& nums, bool pending, Rule* r) {
  if (nums.empty() || NamesSomethingElse(t)) return false;
  bool verb = t.HasAny({"set", "change", "adjust", "put", "make", "go", "drive", "cruise", "do",
                        "hold", "keep", "maintain", "switch", "move", "bring", "target"});
  bool speed_word = t.HasAny({"speed", "cruise", "cruise control", "acc", "mph", "kmh", "km",
                              "miles", "limit"}) ||
                    nums.front().unit.size() > 0;
  // "sixty-five please": a bare number of a speed's size is a target.
  const bool bare =
      t.plain() == std::to_string(std::lround(nums.front().value)) && nums.front().value >= 10;
  if (!verb && !speed_word && !bare) return false;
  if (t.HasAny({"speed limit"}) && !t.HasAny({"set", "go", "drive"})) return false;
  double v = nums.front().value;
  // "set it to 3" could be a gap setting or a speed: ask, unless the unit says.
  if (!speed_word && v <= 4 && !pending) {
    r->intent = Intent::kUnknown;
    r->refined = "Set something to " + std::to_string(std::lround(v)) + ".";
    r->clarification = "Do you mean a following distance of " + std::to_string(std::lround(v)) +
                       " or a speed of " + std::to_string(std::lround(v)) + " MPH?";
    return true;
  }
  r->intent = Intent::kSetSpeed;
  SpokenNumber n = nums.front();
  if (n.unit.empty() && SaysKmh(t)) n.unit = "km/h";
  r->slots.speed = n.mph();
  if (!n.unit.empty()) r->slots.unit = n.unit;
  r->refined = "Set the speed to " + Mph(*r->slots.speed) + ".";
  return true;
}

}  // namespace scadas::grammar
