// What the belief says in a reply, and the driver's answer to its question.
#include <algorithm>
#include <cctype>
#include <cmath>

#include "scadas/agent/scene_belief.hpp"
#include "scadas/core/road_conditions.hpp"

namespace scadas {

std::string DoubtWords(const SceneBelief& belief, const Telemetry& t,
                       const SpeedPolicyParams& policy) {
  std::string clause = belief.DoubtClause(belief.WorstPlausible(t, policy).weather);
  if (clause.empty()) return "";
  clause[0] = static_cast<char>(std::toupper(static_cast<unsigned char>(clause[0])));
  std::string out = clause + ".";
  const BeliefSnapshot s = belief.Snapshot();
  // Ask only when the answer matters: rain is in doubt and planning for it
  // costs 10 mph or more against the likeliest reading.
  // Not while the wipers run: the driver has answered already.
  const bool wipers_on = s.signals.wipers && *s.signals.wipers != Wipers::kOff;
  const bool rain_in_doubt = !s.driver_weather && !wipers_on &&
                             s.weather.Of(Weather::kRain) >= belief.params().plausible &&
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

SignalWords SignalClauses(const BeliefSnapshot& s, const BeliefParams& params,
                          const WeatherRow* planned) {
  SignalWords w;
  if (s.driver_weather || !s.signals_likelihood) return w;  // the driver's word, or no signal on
  const bool wipers_on = s.signals.wipers && *s.signals.wipers != Wipers::kOff;
  if (wipers_on && planned) {
    w.wipers = "your wipers are on, so I'm assuming a " + std::string(planned->surface);
    // Said only when the camera had its own say (frames), not a flat start.
    if (s.frames > 0 && s.camera_weather.Of(Weather::kClear) >= 0.5)
      w.wipers += " although the camera sees a dry one";
  }
  const bool camera_fog = s.frames > 0 && s.camera_weather.Of(Weather::kFog) >= params.plausible;
  if (s.signals.fog_lights.value_or(false) && s.weather.Of(Weather::kFog) >= params.plausible &&
      !camera_fog) {
    w.fog_lights = "your fog lights are on, so I'm allowing for fog";
  }
  return w;
}

std::optional<Weather> HeardWeatherFact(const std::string& utterance) {
  std::string u;
  for (char c : utterance) {
    const unsigned char uc = static_cast<unsigned char>(c);
    if (std::isalpha(uc) || c == ' ')
      u += static_cast<char>(std::tolower(uc));
    else if (c == '\'')
      continue;  // "it's" -> "its"
    else
      u += ' ';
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
  // "its X" / "it is X" for the words each weather is heard by, and the
  // ways of saying it does not rain.
  for (const WeatherRow& r : WeatherTable()) {
    for (std::string_view h : r.heard) {
      if (t == "its " + std::string(h) || t == "it is " + std::string(h)) return r.weather;
    }
  }
  for (const char* dry : {"its not raining", "it is not raining", "it isnt raining", "no rain"}) {
    if (t == dry) return Weather::kClear;
  }
  return std::nullopt;
}

}  // namespace scadas
