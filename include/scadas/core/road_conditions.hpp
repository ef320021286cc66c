// Road conditions: every weather and every light the agent knows, in one
// table (road_conditions.cpp). A weather's row holds its speed-policy
// numbers, its words and its index in every per-weather vector
// (WeatherProbabilities, the weather model's classes, the scene belief).
// The CLI's choices, the error messages, the SQL and the vectors' sizes are
// read from here, so adding a weather is a row.
#pragma once

#include <string>
#include <string_view>
#include <vector>

#include "scadas/core/scene.hpp"  // Weather, Light

namespace scadas {

// A weather is known when it has a row in the table. Readers go by the
// row's properties (its friction, whether it veils the view or lies white on
// the ground), never by its name: a new weather is an enumerator and a row.
struct WeatherRow {
  Weather weather = Weather::kUnknown;
  int index = 0;          // position in every per-weather vector (0..WeatherCount()-1)
  std::string_view word;  // the JSON and CLI spelling, and the description's word: "rain"
  std::vector<std::string_view> synonyms;  // also parsed as this weather: "rainy", "wet"
  std::vector<std::string_view> said;      // words a reply may say it with (the guard's check)

  // The speed policy (docs/speed-policy.md).
  double decel_ftps2 = 11.2;    // braking deceleration on this surface (AASHTO design: dry)
  double limit_fraction = 1.0;  // the surface's cap on the posted limit (1: no cap)
  std::string_view cap_words;   // how far below the limit the cap keeps: "a third"
  std::string_view surface;     // the surface it leaves, "" for a dry road: "wet road"
  std::string_view surface_is;  // the wet-road clause when nothing veils the view
  // The weather itself veils the view (fog): visibility is its own effect,
  // and the policy's words say so ("fog limits visibility to ... and <veil_effect>").
  bool veils_view = false;
  std::string_view veil_effect;  // "wets the road"
  // The visibility it brings: typical (a scene of it with no estimate), and
  // for a veiling weather the range it varies over (a simulated scene's).
  double typical_visibility_m = 1000;
  double visibility_lo_m = 0, visibility_hi_m = 0;
  // It falls as white flakes and lies white on the ground and the road (snow):
  // what a camera sees of it.
  bool white_cover = false;
  // How readily a belief that has seen nothing takes it as possible, against
  // 1 for the others: less for a weather that shows itself (snow lies white
  // by day, and the thermometer tells it), so that not knowing is never a
  // reason to plan for it.
  double unseen_weight = 1;

  // Words in replies.
  std::string_view it_is;               // "it is raining"
  std::string_view taken_as;            // "I'll take it that it's dry here"
  std::string_view in_weather;          // "a while ago in rain"
  std::string_view among_drivers;       // "drivers here in the rain usually choose"
  std::string_view scene_answer;        // "It's raining and the road is wet" (then "." etc.)
  std::vector<std::string_view> heard;  // a driver's "it's X" / "it is X"

  // The car's signals in this weather (the scene belief): P(on | weather).
  double wipers_intermittent = 0, wipers_low = 0, wipers_high = 0, fog_lights = 0;
  // The outside air in it, for the simulated car's thermometer (a mild season).
  double outside_temp_c = 18;
  // The warmest air it happens in (snow: a little above freezing); a car's
  // thermometer reading above it all but rules the weather out.
  double max_temp_c = 99;

  bool Slippery() const { return !surface.empty(); }
};

struct LightRow {
  Light light = Light::kUnknown;
  int index = 0;
  std::string_view word;  // "night"
  std::vector<std::string_view> synonyms;
  std::string_view described;  // in descriptions: "at night" ("" by day)
};

// Every known weather, in index order (kUnknown is not a row).
const std::vector<WeatherRow>& WeatherTable();
int WeatherCount();
// The row of a known weather; nullptr for kUnknown.
const WeatherRow* FindWeather(Weather w);
int WeatherIndex(Weather w);   // -1 for kUnknown
Weather WeatherAt(int index);  // kUnknown out of range
// A scene of this weather with no estimate: its row's visibility (1000 m,
// clear's, for kUnknown).
double TypicalVisibilityM(Weather w);
// The weathers' words in index order, e.g. for a CLI's choices.
std::vector<std::string> WeatherWords();
// The words joined: JoinWeatherWords(", ", " or ") is "clear, rain or fog";
// with `slippery_only`, the weathers that leave a slippery road ("rain or fog").
std::string JoinWeatherWords(std::string_view sep, std::string_view last_sep,
                             bool slippery_only = false);

const std::vector<LightRow>& LightTable();
const LightRow* FindLight(Light l);
std::vector<std::string> LightWords();

}  // namespace scadas
