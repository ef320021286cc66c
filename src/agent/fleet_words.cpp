#include "scadas/agent/fleet_words.hpp"

#include <cmath>

#include "scadas/core/road_conditions.hpp"

namespace scadas {
namespace {

std::string Conditions(const SceneFacts& s) {
  const WeatherRow* w = FindWeather(s.weather);
  std::string words(w ? w->among_drivers : FindWeather(Weather::kClear)->among_drivers);
  if (s.light == Light::kNight) words += " at night";
  return words;
}

}  // namespace

std::string FleetWords(const FleetPlaceSummary& fleet, const SceneFacts& planned,
                       const SpeedRecommendation& policy, int min_drivers) {
  if (fleet.drivers < min_drivers) return "";
  if (fleet.weather != planned.weather || fleet.light != planned.light) return "";
  if (!(fleet.median_mph > 0) || fleet.median_mph > policy.speed_mph) return "";
  return "Drivers here " + Conditions(planned) + " usually choose " +
         FormatSpeed(std::round(fleet.median_mph), policy.units) + ".";
}

}  // namespace scadas
