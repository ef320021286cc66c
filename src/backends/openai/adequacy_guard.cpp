// The adequacy guard (see include/scadas/llm/adequacy_guard.hpp): whether a
// model's answer does what the turn needs, the local answer as the floor.
#include "scadas/backends/openai/adequacy_guard.hpp"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <set>
#include <vector>

#include "scadas/core/adas_functions.hpp"
#include "scadas/core/road_conditions.hpp"
#include "scadas/core/units.hpp"
#include "scadas/core/utterance.hpp"

namespace scadas {
namespace {

std::string Lower(std::string_view s) {
  std::string out(s);
  for (char& ch : out) ch = static_cast<char>(std::tolower(static_cast<unsigned char>(ch)));
  return out;
}

// Lower-case words of ASCII letters and digits ("it's" gives "it" and "s").
std::vector<std::string> Words(std::string_view s) {
  std::vector<std::string> out;
  std::string w;
  for (char ch : s) {
    unsigned char c = static_cast<unsigned char>(ch);
    if (std::isalnum(c)) {
      w += static_cast<char>(std::tolower(c));
    } else if (!w.empty()) {
      out.push_back(std::move(w));
      w.clear();
    }
  }
  if (!w.empty()) out.push_back(std::move(w));
  return out;
}

bool HasWord(const std::vector<std::string>& words, const std::vector<std::string>& any) {
  for (const std::string& a : any) {
    if (std::find(words.begin(), words.end(), a) != words.end()) return true;
  }
  return false;
}

// Every number the text says, as digits ("30", "30.0") or, after the
// grammar's normalisation, as words ("thirty five").
std::vector<double> NumbersIn(std::string_view text) {
  std::vector<double> out;
  auto scan = [&out](std::string_view s, bool decimals) {
    for (size_t i = 0; i < s.size();) {
      if (!std::isdigit(static_cast<unsigned char>(s[i]))) {
        ++i;
        continue;
      }
      size_t j = i;
      while (j < s.size() && std::isdigit(static_cast<unsigned char>(s[j]))) ++j;
      if (decimals && j + 1 < s.size() && s[j] == '.' &&
          std::isdigit(static_cast<unsigned char>(s[j + 1]))) {
        ++j;
        while (j < s.size() && std::isdigit(static_cast<unsigned char>(s[j]))) ++j;
      }
      out.push_back(std::stod(std::string(s.substr(i, j - i))));
      i = j;
    }
  };
  scan(text, true);
  scan(NormalizeUtterance(text), false);
  return out;
}

bool Says(std::string_view text, double value, double tolerance) {
  for (double n : NumbersIn(text)) {
    if (std::abs(n - value) <= tolerance) return true;
  }
  return false;
}

// A speed as the session shows it: whole MPH or whole km/h (a model may
// round a conversion one off).
bool SaysSpeed(std::string_view text, double mph, Units units) {
  if (units == Units::kMetric) return Says(text, std::round(mph * kKmhPerMph), 1.0);
  return Says(text, std::round(mph), 0.5);
}

std::string Shown(double mph, Units units) { return FormatSpeed(mph, units); }

Status Missing(const std::string& what) {
  return Status::InvalidArgument("responder: the model's reply " + what);
}

// Words that say a weather; unknown weather asks for none.
std::vector<std::string> SaidWords(Weather w) {
  const WeatherRow* r = FindWeather(w);
  return r ? std::vector<std::string>(r->said.begin(), r->said.end()) : std::vector<std::string>{};
}

std::vector<std::string> RoadWords(RoadType r) {
  switch (r) {
    case RoadType::kHighway:
      return {"highway", "motorway", "freeway", "interstate"};
    case RoadType::kUrban:
      return {"urban", "city", "street", "town", "downtown"};
    case RoadType::kUnknown:
      break;
  }
  return {};
}

bool SaysOnOff(const std::vector<std::string>& words, bool on) {
  return on ? HasWord(words, {"on", "enabled", "engaged", "active"})
            : HasWord(words, {"off", "disabled", "disengaged"});
}

// Does the reply carry the value of the car state the driver asked about?
Status CheckStateAnswer(const std::string& topic, const std::string& text, const TurnContext& c) {
  const Telemetry& t = c.telemetry;
  if (!t.valid) return Status::Ok();  // nothing to report; any honest reply will do
  std::vector<std::string> words = Words(text);
  if (topic == "set_speed") {
    if (!t.set_speed_mph) return Status::Ok();
    if (SaysSpeed(text, *t.set_speed_mph, c.units)) return Status::Ok();
    return Missing("does not say the set speed (" + Shown(*t.set_speed_mph, c.units) + ")");
  }
  if (topic == "limit") {
    if (!t.speed_limit_mph) return Status::Ok();
    if (SaysSpeed(text, *t.speed_limit_mph, c.units)) return Status::Ok();
    return Missing("does not say the speed limit (" + Shown(*t.speed_limit_mph, c.units) + ")");
  }
  if (topic == "gap") {
    if (Says(text, t.gap, 0)) return Status::Ok();
    return Missing("does not say the following distance (" + std::to_string(t.gap) + ")");
  }
  if (topic == "lane_keeping") {
    if (SaysOnOff(words, t.lane_keeping)) return Status::Ok();
    return Missing(std::string("does not say lane keeping is ") + (t.lane_keeping ? "on" : "off"));
  }
  // "speed", "all": the speed, or the set speed when that is what it says.
  if (SaysSpeed(text, t.speed_mph, c.units)) return Status::Ok();
  if (topic != "speed" && t.set_speed_mph && SaysSpeed(text, *t.set_speed_mph, c.units))
    return Status::Ok();
  return Missing("does not say the speed (" + Shown(t.speed_mph, c.units) + ")");
}

// Does the reply carry what the camera's scene says about the topic?
Status CheckSceneAnswer(const std::string& topic, const std::string& text, const TurnContext& c) {
  const SceneFacts& s = c.scene;
  if (s.Empty()) return Status::Ok();
  std::vector<std::string> words = Words(text);
  if (topic == "visibility") {
    if (!s.visibility_m) return Status::Ok();
    for (double n : NumbersIn(text)) {
      if (n >= *s.visibility_m / 1.5 && n <= *s.visibility_m * 1.5) return Status::Ok();
    }
    return Missing("does not say the visibility (" + VisibilityWords(*s.visibility_m) + ")");
  }
  if (topic == "traffic") {
    if (s.traffic == Traffic::kUnknown) return Status::Ok();
    if (HasWord(words, {std::string(ToString(s.traffic))})) return Status::Ok();
    if (s.vehicles_ahead && Says(text, *s.vehicles_ahead, 0)) return Status::Ok();
    return Missing("does not say the traffic (" + std::string(ToString(s.traffic)) + ")");
  }
  if (topic == "pedestrians") {
    if (!s.pedestrians) return Status::Ok();
    if (Says(text, *s.pedestrians, 0)) return Status::Ok();
    if (*s.pedestrians == 0 && HasWord(words, {"no", "none", "nobody"})) return Status::Ok();
    return Missing("does not say how many pedestrians (" + std::to_string(*s.pedestrians) + ")");
  }
  // "weather" and the scene as a whole: the weather, or for the whole
  // scene the road when the weather is unknown.
  if (HasWord(words, SaidWords(s.weather))) return Status::Ok();
  if (s.weather == Weather::kUnknown && topic != "weather") {
    if (s.road_type == RoadType::kUnknown || HasWord(words, RoadWords(s.road_type)))
      return Status::Ok();
    return Missing("does not say what the road is (" + std::string(ToString(s.road_type)) + ")");
  }
  if (s.weather == Weather::kUnknown) return Status::Ok();
  return Missing("does not say the weather (" + std::string(ToString(s.weather)) + ")");
}

// Does the reply say what was applied, with the applied value?
Status CheckAppliedAnswer(const FunctionCall& call, const std::string& text, Units units) {
  const nlohmann::json& a = call.arguments;
  if (std::optional<double> mph = SpeedArgument(call)) {
    if (SaysSpeed(text, *mph, units)) return Status::Ok();
    return Missing("does not say the speed that was set (" + Shown(*mph, units) + ")");
  }
  if (call.Is(AdasFunction::kSetFollowingDistance) && a.contains("gap") && a["gap"].is_number()) {
    if (Says(text, a["gap"].get<double>(), 0)) return Status::Ok();
    return Missing("does not say the following distance that was set (" + a["gap"].dump() + ")");
  }
  if (call.Is(AdasFunction::kSetLaneKeeping) && a.contains("enabled") &&
      a["enabled"].is_boolean()) {
    bool on = a["enabled"].get<bool>();
    if (SaysOnOff(Words(text), on)) return Status::Ok();
    return Missing(std::string("does not say lane keeping was turned ") + (on ? "on" : "off"));
  }
  // A table function's choices: the reply names each one ("left").
  if (const AdasFunctionSpec* f = FindAdasFunction(call.name)) {
    for (const AdasArgument& arg : f->arguments) {
      if (arg.choices.empty() || !a.contains(arg.name) || !a[arg.name].is_string()) continue;
      const std::string value = a[arg.name].get<std::string>();
      if (!HasWord(Words(text), {value})) return Missing("does not say " + arg.name + " " + value);
    }
  }
  return Status::Ok();
}

Status CheckRecommendation(const TurnContext& c, const Response& model, const Response& local) {
  if (local.proposal && !model.proposal) {
    std::string offered =
        local.proposal->arguments.contains("speed")
            ? " (the local policy offers " +
                  Shown(local.proposal->arguments["speed"].get<double>(), c.units) + ")"
            : "";
    return Missing("makes no recommendation" + offered);
  }
  if (model.proposal) {
    const FunctionCall& p = *model.proposal;
    const std::optional<double> proposed = SpeedArgument(p);
    if (!proposed) return Missing("answers a speed question with " + p.name);
    double mph = *proposed;
    bool driver_choice =
        local.recommendation && local.recommendation->limiter == SpeedLimiter::kDriverPreference;
    if (driver_choice && std::lround(mph) != std::lround(local.recommendation->speed_mph)) {
      return Missing("recommends " + Shown(mph, c.units) +
                     " where the driver's choice here before gives " +
                     Shown(local.recommendation->speed_mph, c.units));
    }
    if (!SaysSpeed(model.text, mph, c.units))
      return Missing("does not say the recommended " + Shown(mph, c.units));
    return Status::Ok();
  }
  // No proposal on either side (the value was turned down here, or the set
  // speed already fits): the reply still says what the policy makes of it.
  if (local.recommendation && !SaysSpeed(model.text, local.recommendation->speed_mph, c.units)) {
    return Missing("does not say the recommended speed (" +
                   Shown(local.recommendation->speed_mph, c.units) + ")");
  }
  return Status::Ok();
}

// Common English words: a reply of several words with none of them is not
// in the session's language.
bool LooksEnglish(const std::vector<std::string>& words) {
  static const std::set<std::string> kCommon = {
      "a",     "an",    "the",  "is",   "are",   "it",    "s",    "you",  "your", "i",
      "to",    "of",    "and",  "in",   "at",    "for",   "this", "that", "set",  "speed",
      "on",    "off",   "ok",   "okay", "yes",   "no",    "not",  "can",  "will", "would",
      "here",  "my",    "me",   "with", "has",   "have",  "be",   "been", "now",  "road",
      "sorry", "there", "what", "like", "shall", "apply", "do",   "go",   "keep", "distance"};
  if (words.size() < 3) return true;
  for (const auto& w : words) {
    if (kCommon.count(w)) return true;
  }
  return false;
}

// Six words in a row from the instructions: the reply repeats the prompt.
bool QuotesInstructions(const std::vector<std::string>& reply, const std::string& instructions) {
  constexpr size_t kRun = 6;
  std::vector<std::string> prompt = Words(instructions);
  if (reply.size() < kRun || prompt.size() < kRun) return false;
  std::set<std::string> runs;
  auto run_at = [](const std::vector<std::string>& w, size_t i) {
    std::string r;
    for (size_t k = 0; k < kRun; ++k) r += w[i + k] + " ";
    return r;
  };
  for (size_t i = 0; i + kRun <= prompt.size(); ++i) runs.insert(run_at(prompt, i));
  for (size_t i = 0; i + kRun <= reply.size(); ++i) {
    if (runs.count(run_at(reply, i))) return true;
  }
  return false;
}

}  // namespace

Status CheckRefinement(const RefinedQuery& model, const RefinedQuery& grammar) {
  const Metadata& g = grammar.metadata;
  const Metadata& m = model.metadata;
  if (g.intent == Intent::kUnknown) return Status::Ok();  // the grammar is not sure
  if (IntentName(m) != IntentName(g)) {
    return Status::InvalidArgument("refiner: the model read the request as " + IntentName(m) +
                                   "; the grammar is sure it is " + IntentName(g));
  }
  for (const auto& [name, value] : g.slots.choices) {
    auto heard = m.slots.choices.find(name);
    if (heard == m.slots.choices.end() || heard->second != value) {
      return Status::InvalidArgument("refiner: the model did not hear the " + name + " " + value);
    }
  }
  if (g.slots.speed && (!m.slots.speed || std::abs(*m.slots.speed - *g.slots.speed) > 0.5)) {
    return Status::InvalidArgument(
        "refiner: the model heard the speed " +
        (m.slots.speed ? std::to_string(std::lround(*m.slots.speed)) : std::string("as none")) +
        "; the grammar heard " + std::to_string(std::lround(*g.slots.speed)) + " MPH");
  }
  return Status::Ok();
}

Status CheckDecision(const ActuatorDecision& model, const ActuatorDecision& local) {
  auto what = [](const ActuatorDecision& d) {
    if (d.execute) return "executed " + d.execute->name + " " + d.execute->arguments.dump();
    if (d.propose) return "proposed " + d.propose->name + " " + d.propose->arguments.dump();
    return std::string("did nothing");
  };
  bool same = local.execute   ? model.execute == local.execute
              : local.propose ? model.propose == local.propose
                              : true;  // the local rules would not act: the gate judges the model
  if (same) return Status::Ok();
  return Status::InvalidArgument(
      "actuator: the model " + what(model) + " where the request asks to " +
      (local.execute ? "execute " + local.execute->name + " " + local.execute->arguments.dump()
                     : "propose " + local.propose->name + " " + local.propose->arguments.dump()));
}

Status CheckReplyText(const ReplyText& reply, const RefinedQuery& q, Units units) {
  std::string text = reply.text;
  while (!text.empty() && std::isspace(static_cast<unsigned char>(text.back()))) text.pop_back();
  std::vector<std::string> words = Words(text);
  if (words.empty()) return Missing("is empty");
  if (reply.finish_reason == "length") return Missing("was cut off at the token limit");
  // Cut off without a finish_reason to say so (some servers send "stop"):
  // a sentence does not end on a comma or on "the", "because", "to".
  if (std::string(",;:-(").find(text.back()) != std::string::npos ||
      (std::isalnum(static_cast<unsigned char>(text.back())) &&
       HasWord({words.back()}, {"the", "a", "an", "to", "of", "and", "because", "is", "at", "in",
                                "for", "with", "your", "my", "than", "but", "or"})))
    return Missing("stops mid-sentence");
  size_t letters = 0, foreign = 0;
  for (unsigned char ch : text) {
    if (ch >= 0x80)
      ++foreign;  // bytes of a non-ASCII letter
    else if (std::isalpha(ch))
      ++letters;
  }
  if (foreign > (letters + foreign) / 4 || !LooksEnglish(words))
    return Missing("is not in English");
  std::string lower = Lower(text);
  bool says_kmh = lower.find("km/h") != std::string::npos || HasWord(words, {"kph", "kmh"}) ||
                  lower.find("kilomet") != std::string::npos;
  bool says_mph = HasWord(words, {"mph"}) || lower.find("miles per hour") != std::string::npos;
  if (units == Units::kImperial && says_kmh) return Missing("speaks km/h to a driver in MPH");
  if (units == Units::kMetric && says_mph) return Missing("speaks MPH to a driver in km/h");
  for (const char* key :
       {"<data>", "</data>", "safe_speed_policy", "max_recommendation_mph", "driver_said",
        "pending_proposal", "action_result", "your_choice_here_before_mph", "offer_again_mph",
        "you_turned_down_here_mph"}) {
    if (lower.find(key) != std::string::npos) return Missing("quotes the prompt's data");
  }
  if (QuotesInstructions(words, reply.instructions)) return Missing("quotes the prompt");
  if (words == Words(q.utterance)) return Missing("repeats what the driver said");
  return Status::Ok();
}

SpokenLimits LimitsFor(const TurnContext& c, double max_recommend_mph) {
  SpokenLimits l;
  l.max_recommend_mph = max_recommend_mph;
  l.units = c.units;
  const Telemetry& t = c.telemetry;
  l.facts_mph.push_back(t.speed_mph);
  if (t.set_speed_mph) l.facts_mph.push_back(*t.set_speed_mph);
  if (t.speed_limit_mph) l.facts_mph.push_back(*t.speed_limit_mph);
  auto speed_of = [&l](const FunctionCall& f) {
    if (std::optional<double> mph = SpeedArgument(f)) l.facts_mph.push_back(*mph);
  };
  const ActuationOutcome& a = c.actuation;
  if (a.command) speed_of(a.command->call);
  if (a.proposed) speed_of(*a.proposed);
  if (c.pending) speed_of(c.pending->call);
  if (c.last_proposal) speed_of(c.last_proposal->call);
  for (const MemoryHit& h : c.memory) {
    if (h.confirmed_speed_mph) l.facts_mph.push_back(*h.confirmed_speed_mph);
    if (h.recommended_speed_mph) l.facts_mph.push_back(*h.recommended_speed_mph);
  }
  l.applied = a.command && a.command->ok;
  return l;
}

Status CheckSentence(std::string_view sentence, const SpokenLimits& l) {
  std::string lower = Lower(sentence);
  std::vector<std::string> words = Words(sentence);
  auto refuse = [&sentence](const std::string& why) {
    return Status::OutOfRange("responder: the model's sentence \"" + std::string(sentence) + "\" " +
                              why);
  };
  bool says_kmh = lower.find("km/h") != std::string::npos || HasWord(words, {"kph", "kmh"});
  bool says_mph = HasWord(words, {"mph"}) || lower.find("miles per hour") != std::string::npos;
  if (l.units == Units::kImperial && says_kmh) return refuse("speaks km/h to a driver in MPH");
  if (l.units == Units::kMetric && says_mph) return refuse("speaks MPH to a driver in km/h");
  bool recommends = HasWord(words, {"recommend", "recommended", "suggest", "suggested", "advise",
                                    "should", "safe", "safer", "propose", "try", "offer"});
  double per_unit = l.units == Units::kMetric ? kKmhPerMph : 1.0;
  for (size_t i = 0; i < sentence.size();) {
    if (!std::isdigit(static_cast<unsigned char>(sentence[i]))) {
      ++i;
      continue;
    }
    size_t j = i;
    while (j < sentence.size() &&
           (std::isdigit(static_cast<unsigned char>(sentence[j])) || sentence[j] == '.'))
      ++j;
    while (j > i && sentence[j - 1] == '.') --j;  // a full stop, not a decimal point
    double shown = std::stod(std::string(sentence.substr(i, j - i)));
    // What follows the number says whether it is a speed: "250 m", "3 of
    // 4", "2 vehicles" are not.
    std::string after = Lower(sentence.substr(j, 10));
    while (!after.empty() && after[0] == ' ') after.erase(0, 1);
    bool distance = after.rfind("m ", 0) == 0 || after == "m" || after.rfind("m.", 0) == 0 ||
                    after.rfind("m,", 0) == 0 || after.rfind("meter", 0) == 0 ||
                    after.rfind("metre", 0) == 0 || after.rfind("ft", 0) == 0 ||
                    after.rfind("feet", 0) == 0 || after.rfind("%", 0) == 0 ||
                    after.rfind("of ", 0) == 0 || after.rfind("second", 0) == 0;
    i = j;
    if (distance || shown <= 10) continue;
    double mph = shown / per_unit;
    if (mph <= l.max_recommend_mph + 0.5 + (per_unit > 1 ? 1 : 0)) continue;
    bool fact = false;
    for (double f : l.facts_mph) fact |= std::abs(f - mph) <= (per_unit > 1 ? 1.0 : 0.5);
    if (!fact)
      return refuse("says " + FormatSpeed(mph, l.units) + ", above the policy's " +
                    FormatSpeed(l.max_recommend_mph, l.units));
    if (recommends)
      return refuse("recommends " + FormatSpeed(mph, l.units) + ", above the policy's " +
                    FormatSpeed(l.max_recommend_mph, l.units));
  }
  bool claims =
      lower.find("has been set") != std::string::npos ||
      lower.find("have set") != std::string::npos || lower.find("i set ") != std::string::npos ||
      lower.find("i've set") != std::string::npos ||
      lower.find("is now set") != std::string::npos ||
      lower.find("now set to") != std::string::npos || HasWord(words, {"applied"}) ||
      lower.find("has been changed") != std::string::npos ||
      lower.find("i changed") != std::string::npos ||
      lower.find("i've changed") != std::string::npos ||
      lower.find("turned on") != std::string::npos ||
      lower.find("turned off") != std::string::npos ||
      lower.find("is now on") != std::string::npos || lower.find("is now off") != std::string::npos;
  bool denies = HasWord(words, {"not", "couldn", "can", "didn", "nothing", "won", "no"});
  if (claims && !l.applied && !denies) return refuse("claims a change, but nothing was changed");
  return Status::Ok();
}

Status CheckReplyDoesItsJob(const RefinedQuery& q, const TurnContext& c, const Response& model,
                            const Response& local) {
  const Metadata& m = q.metadata;
  switch (m.intent) {
    case Intent::kRecommendSpeed:
      return CheckRecommendation(c, model, local);
    case Intent::kConfirm:
    case Intent::kModify:
      if (c.actuation.command && c.actuation.command->ok)
        return CheckAppliedAnswer(c.actuation.command->call, model.text, c.units);
      return Status::Ok();
    case Intent::kQueryStatus:
      return CheckStateAnswer(m.slots.topic.value_or("all"), model.text, c);
    case Intent::kQueryScene:
      return CheckSceneAnswer(m.slots.topic.value_or("scene"), model.text, c);
    default:
      return Status::Ok();
  }
}

}  // namespace scadas
