// What the belief says in a reply, and the driver's answer to its question.
#include <algorithm>
#include <cctype>
#include <cmath>

#include "scadas/agent/scene_belief.hpp"

namespace scadas {

std::string DoubtWords(const SceneBelief& belief, const Telemetry& t,
                       const SpeedPolicyParams& policy) {
  std::string clause = belief.DoubtClause();
  if (clause.empty()) return "";
  clause[0] = static_cast<char>(std::toupper(static_cast<unsigned char>(clause[0])));
  std::string out = clause + ".";
  const BeliefSnapshot s = belief.Snapshot();
  // Ask only when the answer matters: rain is in doubt and planning for it
  // costs 10 mph or more against the likeliest reading.
  const bool rain_in_doubt = !s.driver_weather && s.weather.rain >= belief.params().plausible &&
                             s.weather_call != Weather::kRain;
  if (rain_in_doubt) {
    SceneFacts likely = belief.MostLikely();
    SceneFacts wet = likely;
    wet.weather = Weather::kRain;
    const int dry_mph = RecommendSpeed(likely, t, policy).speed_mph;
    const int wet_mph = RecommendSpeed(wet, t, policy).speed_mph;
    if (std::abs(dry_mph - wet_mph) >= 10) out += " " + SceneBelief::WeatherQuestion();
  }
  return out;
}

std::optional<Weather> HeardWeatherFact(const std::string& utterance) {
  std::string u;
  for (char c : utterance) {
    const unsigned char uc = static_cast<unsigned char>(c);
    if (std::isalpha(uc) || c == ' ') u += static_cast<char>(std::tolower(uc));
    else if (c == '\'') continue;  // "it's" -> "its"
    else u += ' ';
  }
  // Collapse spaces and trim.
  std::string t;
  for (char c : u) {
    if (c == ' ' && (t.empty() || t.back() == ' ')) continue;
    t += c;
  }
  while (!t.empty() && t.back() == ' ') t.pop_back();
  for (const char* lead : {"yes ", "no ", "yeah ", "nope "}) {
    if (t.rfind(lead, 0) == 0) t = t.substr(std::string(lead).size());
  }
  static const std::pair<const char*, Weather> kSaid[] = {
      {"its raining", Weather::kRain},      {"it is raining", Weather::kRain},
      {"its wet", Weather::kRain},          {"it is wet", Weather::kRain},
      {"its not raining", Weather::kClear}, {"it is not raining", Weather::kClear},
      {"it isnt raining", Weather::kClear}, {"its dry", Weather::kClear},
      {"it is dry", Weather::kClear},       {"its clear", Weather::kClear},
      {"it is clear", Weather::kClear},     {"its foggy", Weather::kFog},
      {"it is foggy", Weather::kFog},       {"no rain", Weather::kClear},
  };
  for (const auto& [words, w] : kSaid) {
    if (t == words) return w;
  }
  return std::nullopt;
}

}  // namespace scadas
