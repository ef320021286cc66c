// The road-conditions table (see road_conditions.hpp).
#include "scadas/core/road_conditions.hpp"

namespace scadas {
namespace {

// AASHTO Green Book design deceleration (dry) and the policy's wet-road
// value (friction down by about a quarter); docs/speed-policy.md.
constexpr double kDryDecelFtps2 = 11.2;
constexpr double kWetDecelFtps2 = 8.4;
// Drivers' manuals (e.g. the US CDL manual, 2.6 "Slippery surfaces") say to cut speed by about a
// third on a wet road.
constexpr double kWetLimitFraction = 2.0 / 3.0;
// A snow-covered road: tyre-road friction about 0.2 (packed snow; 0.35 is
// AASHTO's dry design value behind 11.2 ft/s2), so a = 0.2 g = 6.4 ft/s2.
// The CDL manual's same section: "On packed snow, reduce speed by a half, or more."
constexpr double kSnowDecelFtps2 = 6.4;
constexpr double kSnowLimitFraction = 0.5;

std::vector<WeatherRow> MakeWeatherTable() {
  std::vector<WeatherRow> t;
  {
    WeatherRow r;
    r.weather = Weather::kClear;
    r.word = "clear";
    r.synonyms = {"sunny", "dry"};
    r.said = {"clear", "dry", "sunny", "fine"};
    r.decel_ftps2 = kDryDecelFtps2;
    r.typical_visibility_m = 1000;
    r.it_is = "clear";
    r.taken_as = "dry";
    r.in_weather = "in clear weather";
    r.among_drivers = "in clear weather";
    r.scene_answer = "It's clear";
    r.heard = {"dry", "clear"};
    // In dry weather wipers run only for a washer squirt or a truck's spray,
    // rarer the faster; fog lights almost never.
    r.wipers_intermittent = 0.04, r.wipers_low = 0.015, r.wipers_high = 0.005;
    r.fog_lights = 0.02;
    r.outside_temp_c = 18;
    t.push_back(r);
  }
  {
    WeatherRow r;
    r.weather = Weather::kRain;
    r.word = "rain";
    r.synonyms = {"rainy", "wet"};
    r.said = {"rain", "raining", "rainy", "wet", "showers"};
    r.decel_ftps2 = kWetDecelFtps2;
    r.limit_fraction = kWetLimitFraction;
    r.cap_words = "a third";
    r.surface = "wet road";
    r.surface_is = "the road is wet";
    r.typical_visibility_m = 300;
    r.it_is = "raining";
    r.taken_as = "raining";
    r.in_weather = "in rain";
    r.among_drivers = "in the rain";
    r.scene_answer = "It's raining and the road is wet";
    r.heard = {"raining", "wet"};
    // In rain wipers run, faster in harder rain; some use fog lights in heavy rain.
    r.wipers_intermittent = 0.30, r.wipers_low = 0.35, r.wipers_high = 0.20;
    r.fog_lights = 0.08;
    r.outside_temp_c = 11;
    t.push_back(r);
  }
  {
    WeatherRow r;
    r.weather = Weather::kFog;
    r.word = "fog";
    r.synonyms = {"foggy", "mist", "haze"};
    r.said = {"fog", "foggy", "mist", "misty", "haze"};
    // Fog wets the road as rain does: with the same friction and the same
    // cap, fog at a visibility can never come out faster than rain at a longer one.
    r.decel_ftps2 = kWetDecelFtps2;
    r.limit_fraction = kWetLimitFraction;
    r.cap_words = "a third";
    r.surface = "wet road";
    r.surface_is = "the road is wet";
    r.veils_view = true;
    r.veil_effect = "wets the road";
    r.typical_visibility_m = 60;
    r.visibility_lo_m = 40, r.visibility_hi_m = 150;
    r.it_is = "foggy";
    r.taken_as = "foggy";
    r.in_weather = "in fog";
    r.among_drivers = "in fog";
    r.scene_answer = "It's foggy";
    r.heard = {"foggy"};
    // In fog the screen mists and some drivers wipe it now and then; about
    // half the drivers use fog lights (the law: visibility under 100 m).
    r.wipers_intermittent = 0.12, r.wipers_low = 0.05, r.wipers_high = 0.01;
    r.fog_lights = 0.45;
    r.outside_temp_c = 10;  // cool still air; a night of it (5 less) still above snow's 4
    t.push_back(r);
  }
  {
    WeatherRow r;
    r.weather = Weather::kSnow;
    r.word = "snow";
    r.synonyms = {"snowy", "snowing", "snowfall"};
    r.said = {"snow", "snowy", "snowing", "snow-covered", "icy"};
    r.decel_ftps2 = kSnowDecelFtps2;
    r.limit_fraction = kSnowLimitFraction;
    r.cap_words = "half";
    r.surface = "snow-covered road";
    r.surface_is = "snow covers the road";
    // Falling snow hides the distance less than fog: a few hundred metres.
    r.typical_visibility_m = 250;
    r.white_cover = true;
    r.unseen_weight = 0.1;
    r.it_is = "snowing";
    r.taken_as = "snowy";
    r.in_weather = "in snow";
    r.among_drivers = "in snow";
    r.scene_answer = "It's snowing and the road is covered";
    r.heard = {"snowing", "snowy", "icy"};
    // Snow sticks to the glass: wipers run in most snowfall, slower than in
    // rain; fog lights somewhat more often than in rain.
    r.wipers_intermittent = 0.35, r.wipers_low = 0.30, r.wipers_high = 0.10;
    r.fog_lights = 0.15;
    r.outside_temp_c = -3;
    r.max_temp_c = 4;  // wet snow falls up to about 4 C and melts on a road above it
    t.push_back(r);
  }
  for (size_t i = 0; i < t.size(); ++i) t[i].index = static_cast<int>(i);
  return t;
}

std::vector<LightRow> MakeLightTable() {
  std::vector<LightRow> t(2);
  t[0].light = Light::kDay;
  t[0].word = "day";
  t[0].synonyms = {"daylight"};
  t[1].light = Light::kNight;
  t[1].word = "night";
  t[1].synonyms = {"dark"};
  t[1].described = "at night";
  for (size_t i = 0; i < t.size(); ++i) t[i].index = static_cast<int>(i);
  return t;
}

}  // namespace

const std::vector<WeatherRow>& WeatherTable() {
  static const std::vector<WeatherRow> table = MakeWeatherTable();
  return table;
}

int WeatherCount() { return static_cast<int>(WeatherTable().size()); }

const WeatherRow* FindWeather(Weather w) {
  for (const WeatherRow& r : WeatherTable()) {
    if (r.weather == w) return &r;
  }
  return nullptr;
}

int WeatherIndex(Weather w) {
  const WeatherRow* r = FindWeather(w);
  return r ? r->index : -1;
}

Weather WeatherAt(int index) {
  return index >= 0 && index < WeatherCount() ? WeatherTable()[index].weather : Weather::kUnknown;
}

double TypicalVisibilityM(Weather w) {
  const WeatherRow* r = FindWeather(w);
  return r ? r->typical_visibility_m : FindWeather(Weather::kClear)->typical_visibility_m;
}

std::vector<std::string> WeatherWords() {
  std::vector<std::string> out;
  for (const WeatherRow& r : WeatherTable()) out.emplace_back(r.word);
  return out;
}

std::string JoinWeatherWords(std::string_view sep, std::string_view last_sep, bool slippery_only) {
  std::vector<std::string_view> words;
  for (const WeatherRow& r : WeatherTable()) {
    if (!slippery_only || r.Slippery()) words.push_back(r.word);
  }
  std::string out;
  for (size_t i = 0; i < words.size(); ++i) {
    if (i > 0) out += i + 1 == words.size() ? last_sep : sep;
    out += words[i];
  }
  return out;
}

const std::vector<LightRow>& LightTable() {
  static const std::vector<LightRow> table = MakeLightTable();
  return table;
}

const LightRow* FindLight(Light l) {
  for (const LightRow& r : LightTable()) {
    if (r.light == l) return &r;
  }
  return nullptr;
}

std::vector<std::string> LightWords() {
  std::vector<std::string> out;
  for (const LightRow& r : LightTable()) out.emplace_back(r.word);
  return out;
}

}  // namespace scadas
