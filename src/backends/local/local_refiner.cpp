// The local backend's refiner: a small grammar over normalised speech.
//
// Rules are ordered from the most specific to the most general; the first
// that matches decides the intent. Word tests work on " " + text + " " so a
// phrase matches whole words only.
#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdlib>
#include <regex>
#include <string>
#include <vector>

#include "scadas/backends/local/intent_classifier.hpp"
#include "scadas/backends/local/local_modules.hpp"
#include "scadas/core/adas_function.hpp"
#include "scadas/core/refiner.hpp"
#include "scadas/core/utterance.hpp"

namespace scadas {
namespace {

constexpr double kMphPerKmh = 0.621371;
constexpr double kDefaultSpeedStepMph = 5;

class Text {
 public:
  explicit Text(std::string normalized)
      : s_(" " + normalized + " "), plain_(std::move(normalized)) {}
  // Whole-phrase containment.
  bool Has(const char* phrase) const {
    return s_.find(std::string(" ") + phrase + " ") != std::string::npos;
  }
  bool HasAny(std::initializer_list<const char*> phrases) const {
    for (const char* p : phrases) {
      if (Has(p)) return true;
    }
    return false;
  }
  bool StartsWith(const char* phrase) const {
    return s_.rfind(std::string(" ") + phrase + " ", 0) == 0;
  }
  bool StartsWithAny(std::initializer_list<const char*> phrases) const {
    for (const char* p : phrases) {
      if (StartsWith(p)) return true;
    }
    return false;
  }
  bool Matches(const std::regex& re) const { return std::regex_search(s_, re); }
  const std::string& plain() const { return plain_; }
  const std::string& padded() const { return s_; }

 private:
  std::string s_;
  std::string plain_;
};

struct SpokenNumber {
  double value = 0;  // as said
  std::string unit;  // "mph", "km/h" or "" when not said
  double mph() const { return unit == "km/h" ? value * kMphPerKmh : value; }
};

// No speed, gap or change anyone means has more digits than this; a longer
// run of digits (a recogniser's garble, or 400 nines) is not read as a
// number, so the refiner asks for the value instead of guessing one.
constexpr size_t kMaxNumberDigits = 6;

// All numbers in the text with the unit said right after them.
std::vector<SpokenNumber> Numbers(const Text& t) {
  static const std::regex kNum(
      R"( (\d+(?:\.\d+)?)(?= ((?:mph|kmh|miles|km|kilometers|kilometres))?))");
  std::vector<SpokenNumber> out;
  for (auto it = std::sregex_iterator(t.padded().begin(), t.padded().end(), kNum);
       it != std::sregex_iterator(); ++it) {
    const std::string digits = (*it)[1].str();
    const size_t whole_end = std::min(digits.find('.'), digits.size());
    const size_t first_significant = std::min(digits.find_first_not_of('0'), whole_end);
    if (whole_end - first_significant > kMaxNumberDigits) continue;
    SpokenNumber n;
    n.value = std::strtod(digits.c_str(), nullptr);
    std::string u = (*it)[2].matched ? (*it)[2].str() : "";
    if (u == "kmh" || u == "km" || u == "kilometers" || u == "kilometres")
      n.unit = "km/h";
    else if (u == "mph" || u == "miles")
      n.unit = "mph";
    out.push_back(n);
  }
  return out;
}

// Near-homophones a recogniser delivers for the words the grammar keys on
// ("said speed", "lain keeping", "cruz control"), put back word by word.
std::string RepairSlips(const std::string& normalized) {
  static const std::pair<const char*, const char*> kSlips[] = {
      {" said speed ", " set speed "}, {" sit speed ", " set speed "}, {" sit the ", " set the "},
      {" sped ", " speed "},           {" lain ", " lane "},           {" cruz ", " cruise "},
      {" crews ", " cruise "},         {" distant ", " distance "},    {" follow in ", " following "},
      {" whether ", " weather "},      {" reckon mend ", " recommend "}, {" be for ", " before "},
      {" fast her ", " faster "},      {" lane keep in ", " lane keeping "},
  };
  std::string s = " " + normalized + " ";
  for (const auto& [from, to] : kSlips) {
    for (size_t p = s.find(from); p != std::string::npos; p = s.find(from, p)) {
      s.replace(p, std::string(from).size(), to);
    }
  }
  // "set speed too 50" / "set speed 2 50": "to" heard as a number word.
  static const std::regex kToBeforeNumber(R"( (too|2) (\d{2,3}) )");
  s = std::regex_replace(s, kToBeforeNumber, " to $2 ");
  return s.substr(1, s.size() - 2);
}

// Openers that carry no request ("okay so", "quick question", "hey car"):
// dropped so that "okay so how's the weather" is not read as an "okay".
std::string StripOpeners(std::string s) {
  static const char* const kOpeners[] = {"okay so ", "ok so ", "alright so ", "so ", "right ",
                                         "well ",    "car ",   "quick question ", "just wondering ",
                                         "i was wondering ", "i wonder ", "like ", "just ", "oh "};
  for (bool again = true; again;) {
    again = false;
    for (const char* o : kOpeners) {
      const std::string opener(o);
      if (s.size() > opener.size() && s.compare(0, opener.size(), opener) == 0) {
        s.erase(0, opener.size());
        again = true;
      }
    }
  }
  return s;
}

bool SaysKmh(const Text& t) {
  return t.HasAny({"kmh", "km", "kilometers", "kilometres", "metric"});
}

struct Rule {
  Intent intent;
  Slots slots;
  std::string refined;
  std::optional<std::string> clarification;
  bool fell_through = false;  // no rule matched: the generic "what would you like?"
};

std::string Mph(double v) { return std::to_string(std::lround(v)) + " MPH"; }

// --- individual recognisers; each returns true and fills *r when it matches ---

bool IsRejection(const Text& t) {
  if (t.StartsWithAny({"no", "nah", "nope", "cancel", "never mind", "nevermind", "forget it",
                       "leave it", "do not", "not now", "not really", "no thanks", "no thank you",
                       "negative", "skip it", "hold off", "keep it", "stop", "not right now",
                       "let us not"})) {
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

bool AboutLaneKeeping(const Text& t) {
  return t.HasAny({"lane keeping", "lane keep", "lane assist", "lane keep assist",
                   "lane centering", "lane centring", "lane departure", "lka", "lane control",
                   "lane support", "lane following", "steering assist", "autosteer", "lane thing",
                   "in my lane", "in the lane", "in lane", "in your lane", "hold the lane",
                   "holding the lane", "between the lines", "centered", "centred",
                   "steering for me", "steer myself", "let me steer", "quit steering",
                   "of the steering", "nudging the wheel"});
}

bool LaneKeeping(const Text& t, Rule* r) {
  if (!AboutLaneKeeping(t)) return false;
  // "let me steer myself", "stop keeping me in the lane": the driver takes the wheel back.
  const bool off = t.HasAny({"off", "disable", "deactivate", "turn off", "switch off", "shut off",
                             "stop", "disengage", "no longer", "without", "no more", "get rid of",
                             "do not want", "quit", "let go", "steer myself", "let me steer",
                             "i will steer"});
  const bool on_explicit = t.HasAny({"turn on", "switch on", "enable", "activate", "engage",
                                     "back on", "resume"});
  // "keep me in my lane", "can I have lane assist": asking for the help.
  const bool on_soft = t.HasAny({"on", "start", "keep me", "keep us", "keep the car", "stay in",
                                 "help me", "hold the lane", "can i have", "i want",
                                 "make sure"});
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

bool FollowingDistance(const Text& t, const std::vector<SpokenNumber>& nums, Rule* r) {
  bool about_gap =
      t.HasAny({"distance", "gap", "following", "tailgating", "tailgate", "room", "space",
                "back off", "car ahead", "car in front", "vehicle ahead", "vehicle in front",
                "follow closer", "closer", "further back", "farther back", "headway",
                "drop back", "hang back", "too close", "follow so close", "follow a bit",
                "follow tighter"});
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

// "have I been here before", "do you recognise this road": the driver asks
// whether memory knows this place.
bool BeenHereBefore(const Text& t) {
  return t.HasAny({"been here", "been on this", "been this way", "i have been", "we have been",
                   "driven this", "driven here", "come through here", "came through here",
                   "passed through", "remember this", "recognise this", "recognize this",
                   "do we know this", "was i here", "were we here", "drive this way",
                   "drove this way", "past choices", "my past", "what did i do here"});
}

bool Audit(const Text& t, Rule* r) {
  bool past =
      t.HasAny({"last time", "before", "previously", "usually", "normally", "typically", "history",
                "in the past", "did i", "have i", "my preference", "my preferences", "i chose",
                "i picked", "i usually", "earlier", "what have i"});
  bool choice = t.HasAny({"pick",    "picked",    "choose", "chose",   "chosen",     "set",
                          "select",  "selected",  "use",    "used",    "accept",     "accepted",
                          "go with", "went with", "prefer", "history", "preference", "preferences",
                          "drive",   "drove",     "decide", "decided", "pick here",  "speed"});
  if (BeenHereBefore(t)) {
    past = choice = true;
  }
  if (!past || !choice) return false;
  if (BeenHereBefore(t) || t.HasAny({"do i usually", "do i normally", "do i typically", "did i", "have i", "what is my",
                "show", "tell me", "what", "how", "remind", "history", "my preference"}) ||
      t.StartsWith("what")) {
    r->intent = Intent::kAuditHistory;
    r->slots.here = t.HasAny({"here", "this place", "this spot", "this road", "this stretch",
                              "this way", "somewhere"});
    if (t.HasAny({"fog", "foggy", "mist"}))
      r->slots.weather = Weather::kFog;
    else if (t.HasAny({"rain", "rainy", "raining", "wet"}))
      r->slots.weather = Weather::kRain;
    else if (t.HasAny({"clear", "sunny", "dry"}))
      r->slots.weather = Weather::kClear;
    r->refined = std::string("What did I choose") + (r->slots.here ? " here" : "") +
                 (r->slots.weather ? " in " + std::string(ToString(*r->slots.weather)) : "") +
                 " before?";
    return true;
  }
  return false;
}

bool Explain(const Text& t, Rule* r) {
  if (t.StartsWithAny({"why", "explain", "how come", "what makes you"}) ||
      t.HasAny({"how did you come up", "how did you get", "how did you decide",
                "what is that based on", "what is it based on", "why that", "why is that",
                "reasoning", "the reason", "explain", "makes you say", "come from"})) {
    r->intent = Intent::kExplain;
    r->refined = "Explain the last recommendation.";
    return true;
  }
  return false;
}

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

// "set the temperature to 21", "volume up 5": a number for something else.
bool NamesSomethingElse(const Text& t) {
  return t.HasAny({"temperature", "degrees", "volume", "fan", "ac", "heat", "heater", "alarm",
                   "timer", "radio", "station", "channel", "track", "song", "window", "seat",
                   "exit", "miles to", "fuel", "battery", "range", "minutes", "oclock"});
}

// How a number is said decides whether it is a step or a target: "add 10
// mph", "take 5 off", "10 more", "by 5" are steps; "to 40", "say 30",
// "around 55" are targets. Without either the number reads as a step
// ("slow down 10"), as it always has.
enum class NumberRole { kNone, kStepUp, kStepDown, kStep, kTarget };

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
  bool down = role == NumberRole::kStepDown ||
              t.HasAny({"slow down", "slower", "slow it down", "reduce", "lower", "decrease",
                        "drop", "decelerate", "ease off", "bring it down", "take it down",
                        "knock it down", "turn it down", "less speed", "brake", "dial it back",
                        "back it down", "go down", "come down", "back it off"}) ||
              t.StartsWith("slow");
  bool up = role == NumberRole::kStepUp ||
            t.HasAny({"speed up", "speed it up", "faster", "increase", "raise", "bump",
                      "accelerate", "pick up the pace", "quicker", "bring it up", "up it",
                      "turn it up", "more speed", "go up", "crank it up", "step it up", "push it",
                      "up the speed"});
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
  const bool bare = t.plain() == std::to_string(std::lround(nums.front().value)) &&
                    nums.front().value >= 10;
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

// "is lane keeping on", "what is my following distance set to", "is the
// cruise at 70": a question about a setting is answered, never read as a
// change to it (the words "set" and "on" in it are not commands).
bool IsQuestion(const Text& t) {
  if (t.StartsWithAny({"can you", "could you", "would you", "will you"})) {
    return t.StartsWithAny({"can you tell", "could you tell", "would you tell", "can you check",
                            "could you check"});
  }
  if (t.StartsWithAny({"how about", "what about"})) return false;
  return t.StartsWithAny({"what", "which", "how", "is", "are", "am i", "do i", "do we",
                          "do you", "does", "did you", "was", "tell me", "remind me", "check"});
}

bool SettingQuestion(const Text& t, Rule* r) {
  if (!IsQuestion(t)) return false;
  // "is 60 safe here", "should I slow down": advice, not a reading.
  if (t.HasAny({"safe", "should", "ok", "okay", "fine", "alright", "too fast", "too slow",
                "recommend", "suggest", "good", "best", "better", "sensible", "advice",
                "makes sense", "can i", "could i"})) {
    return false;
  }
  struct Topic {
    bool asked;
    const char* topic;
    const char* refined;
  };
  const Topic topics[] = {
      {AboutLaneKeeping(t), "lane_keeping", "Is lane keeping on?"},
      {t.HasAny({"following distance", "distance setting", "gap", "following", "how far back",
                 "set to follow"}),
       "gap", "What is the following distance setting?"},
      {t.HasAny({"limit"}), "limit", "What is the speed limit here?"},
      {t.HasAny({"set speed", "cruise", "speed set", "set the speed", "you set the speed",
                 "speed have you set", "am i set", "set to", "set at"}),
       "set_speed", "What is my set speed?"},
      {t.HasAny({"my speed", "how fast am i", "speed am i", "current speed", "how fast are we"}),
       "speed", "How fast am I going?"},
  };
  for (const Topic& topic : topics) {
    if (!topic.asked) continue;
    r->intent = Intent::kQueryStatus;
    r->slots.topic = topic.topic;
    r->refined = topic.refined;
    return true;
  }
  return false;
}

bool QueryStatus(const Text& t, Rule* r) {
  struct Topic {
    std::initializer_list<const char*> words;
    const char* topic;
    const char* refined;
  };
  static const Topic kTopics[] = {
      {{"set speed", "cruise speed", "cruise set", "cruise control set", "acc set", "set to",
        "target speed", "cruise at", "cruise control at"},
       "set_speed",
       "What is my set speed?"},
      {{"speed limit", "limit here", "posted limit", "limit on this road", "the limit"},
       "limit",
       "What is the speed limit here?"},
      {{"how fast am i", "my speed", "current speed", "how fast are we", "what speed am i",
        "what speed are we", "going right now", "doing right now", "my current speed",
        "speedometer"},
       "speed",
       "How fast am I going?"},
      {{"settings", "status", "what is on", "everything set", "adas", "cruise control on", "acc on",
        "is cruise"},
       "all",
       "What are my current driver-assistance settings?"},
  };
  bool question =
      t.StartsWithAny({"what", "how", "is", "are", "tell", "show", "give", "check", "can you tell",
                       "could you tell", "do you know", "which", "remind"}) ||
      t.HasAny({"what is", "how fast am", "tell me"});
  if (!question) return false;
  for (const auto& topic : kTopics) {
    for (const char* w : topic.words) {
      if (t.Has(w)) {
        r->intent = Intent::kQueryStatus;
        r->slots.topic = topic.topic;
        r->refined = topic.refined;
        return true;
      }
    }
  }
  return false;
}

bool QueryScene(const Text& t, Rule* r) {
  struct Topic {
    std::initializer_list<const char*> words;
    const char* topic;
    const char* refined;
  };
  static const Topic kTopics[] = {
      {{"visibility", "how far can", "see far", "how far ahead can"},
       "visibility",
       "How far can I see?"},
      {{"weather", "raining", "rain", "foggy", "fog", "wet", "sunny", "misty", "snowing"},
       "weather",
       "What is the weather like?"},
      {{"traffic", "cars ahead", "vehicles ahead", "busy", "congested", "congestion",
        "cars in front", "cars", "in front",
        "how many cars"},
       "traffic",
       "How is the traffic?"},
      {{"pedestrian", "pedestrians", "people", "anyone", "walkers", "crossing", "walking"},
       "pedestrians",
       "Are there pedestrians?"},
      {{"what do you see", "what can you see", "what you see", "describe", "scene", "road ahead", "road conditions",
        "conditions", "what is ahead", "anything ahead", "look like", "what is it like",
        "what kind of road", "the road", "surroundings", "around us", "what is out there",
        "going on", "happening", "ahead"},
       "scene",
       "Describe the current scene."},
  };
  bool question = t.StartsWithAny({"what", "how", "is", "are", "tell", "describe", "any",
                                   "anything", "can you", "could you", "do you", "give", "look",
                                   "check", "whats", "there", "which"}) ||
                  t.HasAny({"what is", "is there", "are there", "tell me", "describe"});
  if (!question) return false;
  for (const auto& topic : kTopics) {
    for (const char* w : topic.words) {
      if (t.Has(w)) {
        r->intent = Intent::kQueryScene;
        r->slots.topic = topic.topic;
        r->refined = topic.refined;
        return true;
      }
    }
  }
  return false;
}

bool Modify(const Text& t, const std::vector<SpokenNumber>& nums,
            const std::optional<std::string>& pending, Rule* r) {
  if (!pending || nums.empty() || NamesSomethingElse(t)) return false;
  const std::optional<AdasFunction> fn = ParseAdasFunction(*pending);
  // "set the gap to 3" while a speed awaits a decision is a new request.
  bool names_gap = t.HasAny({"distance", "gap", "following", "lane"});
  bool names_speed = t.HasAny({"speed", "mph", "kmh", "miles", "km", "lane"});
  if ((fn == AdasFunction::kSetSpeed && names_gap) ||
      (fn == AdasFunction::kSetFollowingDistance && names_speed) ||
      fn == AdasFunction::kSetLaneKeeping) {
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

void SetFlags(Metadata* m) {
  switch (m->intent) {
    case Intent::kRecommendSpeed:
      m->sensing_required = m->vision_required = m->memory_required = true;
      break;
    case Intent::kQueryScene:
      m->sensing_required = m->vision_required = true;
      break;
    case Intent::kSetSpeed:
    case Intent::kAdjustSpeed:
    case Intent::kSetFollowingDistance:
    case Intent::kSetLaneKeeping:
      m->sensing_required = m->actuation_required = true;
      break;
    case Intent::kConfirm:
    case Intent::kModify:
      m->sensing_required = m->actuation_required = m->memory_required = true;
      break;
    case Intent::kReject:
      m->memory_required = true;
      break;
    case Intent::kQueryStatus:
      m->sensing_required = true;
      break;
    case Intent::kAuditHistory:
      m->memory_required = true;
      m->sensing_required = m->slots.here;
      break;
    case Intent::kExplain:
    case Intent::kUnknown:
      break;
  }
}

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

// What a classifier's guess means, for a question back to the driver.
const char* GuessInWords(Intent i) {
  switch (i) {
    case Intent::kRecommendSpeed: return "a speed recommendation";
    case Intent::kSetSpeed: return "a new set speed";
    case Intent::kAdjustSpeed: return "a change of speed";
    case Intent::kSetFollowingDistance: return "a different following distance";
    case Intent::kSetLaneKeeping: return "lane keeping switched";
    case Intent::kQueryScene: return "a description of the road";
    case Intent::kQueryStatus: return "your current settings";
    case Intent::kAuditHistory: return "what you chose here before";
    case Intent::kConfirm: return "to accept the proposal";
    case Intent::kReject: return "to leave things as they are";
    case Intent::kModify: return "a different value";
    case Intent::kExplain: return "the reason for my suggestion";
    case Intent::kUnknown: break;
  }
  return "something else";
}

Rule Ask(const Rule& heard, std::string question) {
  Rule r;
  r.intent = Intent::kUnknown;
  r.refined = heard.refined;
  r.clarification = std::move(question);
  return r;
}

// The classifier's guess made into a rule when the grammar found none. A
// guess that would change the car takes its values from the words (a lone
// number, an on or off); when the words do not give them, it asks.
Rule FromGuess(const Text& t, const IntentGuess& g, const RefinerContext& ctx, const Rule& heard) {
  // A change to the car is never guessed for a request about something else.
  if (IsActuating(g.intent) && NamesSomethingElse(t)) return heard;
  Rule r;
  r.intent = g.intent;
  const auto nums = Numbers(t);
  switch (g.intent) {
    case Intent::kRecommendSpeed:
      r.refined = "What speed is safe for this road?";
      return r;
    case Intent::kQueryScene:
      r.slots.topic = "scene";
      r.refined = "Describe the current scene.";
      return r;
    case Intent::kQueryStatus:
      r.slots.topic = "all";
      r.refined = "What are my current driver-assistance settings?";
      return r;
    case Intent::kAuditHistory:
      r.slots.here = true;
      r.refined = "What did I choose here before?";
      return r;
    case Intent::kExplain:
      r.refined = "Explain the last recommendation.";
      return r;
    case Intent::kReject:
      r.refined = "Do not apply the pending proposal.";
      return r;
    case Intent::kConfirm:
      r.refined = "Apply the pending proposal.";
      return r;
    case Intent::kSetLaneKeeping: {
      const bool off = t.HasAny({"off", "disable", "stop", "no more", "do not", "quit", "let go",
                                 "myself"});
      r.slots.enabled = !off;
      r.refined = off ? "Turn lane keeping off." : "Turn lane keeping on.";
      return r;
    }
    case Intent::kSetSpeed:
    case Intent::kModify:
      if (nums.size() == 1 && (g.intent == Intent::kSetSpeed || ctx.pending_function)) {
        SpokenNumber n = nums.front();
        if (n.unit.empty() && SaysKmh(t)) n.unit = "km/h";
        if (g.intent == Intent::kModify && ctx.pending_function &&
            ParseAdasFunction(*ctx.pending_function) == AdasFunction::kSetFollowingDistance) {
          r.slots.gap = static_cast<int>(std::lround(n.value));
          r.refined = "Change the proposal to following distance " + std::to_string(*r.slots.gap) + ".";
          return r;
        }
        r.slots.speed = n.mph();
        if (!n.unit.empty()) r.slots.unit = n.unit;
        r.refined = (g.intent == Intent::kModify ? "Change the proposal to " : "Set the speed to ") +
                    Mph(*r.slots.speed) + ".";
        return r;
      }
      return Ask(heard, "What speed would you like?");
    case Intent::kAdjustSpeed:
      return Ask(heard, "Do you want to go faster or slower, and by how much?");
    case Intent::kSetFollowingDistance:
      return Ask(heard, "Do you want more or less distance to the car ahead?");
    case Intent::kUnknown:
      break;
  }
  return heard;
}

// Grammar and classifier together. The grammar, written for the phrasings it
// knows, decides; the classifier, which generalises by resemblance, fills in
// when the grammar found nothing, and when the two disagree about something
// that would change the car, the driver is asked instead of guessed for.
Rule Reconcile(const Text& t, Rule grammar, const IntentGuess& guess, const RefinerContext& ctx) {
  if (guess.intent == grammar.intent) return grammar;
  if (grammar.fell_through) return guess.FillsIn() ? FromGuess(t, guess, ctx, grammar) : grammar;
  if (!guess.Confident()) return grammar;
  if (IsActuating(grammar.intent) && guess.intent != Intent::kUnknown) {
    std::string heard = grammar.refined;
    if (!heard.empty() && heard.back() == '.') heard.pop_back();
    if (!heard.empty()) heard[0] = static_cast<char>(std::tolower(static_cast<unsigned char>(heard[0])));
    return Ask(grammar, "Just to be sure: should I " + heard + ", or did you want " +
                            GuessInWords(guess.intent) + "?");
  }
  return grammar;
}

class LocalRefiner final : public Refiner {
 public:
  Result<RefinedQuery> Refine(std::string_view utterance, const RefinerContext& ctx) override {
    Text t(StripOpeners(RepairSlips(NormalizeUtterance(utterance))));
    Rule rule = Reconcile(t, Classify(t, ctx),
                          IntentClassifier::Default().Classify(utterance, ctx.pending_function),
                          ctx);
    RefinedQuery q;
    q.utterance = std::string(utterance);
    q.refined = rule.refined;
    q.metadata.intent = rule.intent;
    q.metadata.slots = rule.slots;
    q.metadata.clarification = rule.clarification;
    Slots& s = q.metadata.slots;
    if (ctx.metric_units && !s.unit) {
      // The driver speaks in the units the car shows.
      if (s.speed) s.speed = *s.speed * kMphPerKmh;
      if (s.delta) s.delta = *s.delta * kMphPerKmh;
      if (s.speed || s.delta) s.unit = "km/h";
    }
    SetFlags(&q.metadata);
    return q;
  }
};

}  // namespace

std::unique_ptr<Refiner> MakeLocalRefiner() {
  // The classifier is trained from the embedded corpus on first use (about
  // 0.1 s): do it now, at start-up, not in the driver's first turn.
  IntentClassifier::Default();
  return std::make_unique<LocalRefiner>();
}

bool LooksSceneRelated(std::string_view utterance) {
  Text t(NormalizeUtterance(utterance));
  return t.HasAny({"safe", "recommend", "suggest", "how fast should", "good speed",
                   "what speed should", "weather", "fog", "foggy", "rain", "raining", "visibility",
                   "see", "road ahead", "conditions", "traffic", "pedestrians", "describe",
                   "ahead"});
}

}  // namespace scadas
