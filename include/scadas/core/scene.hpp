// SceneFacts and Telemetry: what the agent knows about the road and the car.
//
// SceneFacts come from the vision module (or directly from a replay line's
// "scene"); Telemetry comes from the vehicle (SUMO bridge or the virtual
// vehicle). Both are plain values with JSON forms that match DESIGN.md.
// Speeds a person sees are in mph; distances in metres.
#pragma once

#include <nlohmann/json_fwd.hpp>
#include <optional>
#include <string>
#include <string_view>

#include "scadas/core/status.hpp"

namespace scadas {

enum class RoadType { kUnknown, kHighway, kUrban };
enum class Weather { kUnknown, kClear, kRain, kFog, kSnow };
enum class Light { kUnknown, kDay, kNight };
enum class Traffic { kUnknown, kLight, kModerate, kHeavy };

std::string_view ToString(RoadType v);
std::string_view ToString(Weather v);
std::string_view ToString(Light v);
std::string_view ToString(Traffic v);
// Parse the JSON spelling; also accept common synonyms ("city"/"urban",
// "freeway"/"highway", "sunny"/"clear", "rainy"/"rain", "foggy"/"fog").
// Return false when the word is not recognised.
bool ParseRoadType(std::string_view s, RoadType* out);
bool ParseWeather(std::string_view s, Weather* out);
bool ParseLight(std::string_view s, Light* out);
bool ParseTraffic(std::string_view s, Traffic* out);

struct SceneFacts {
  RoadType road_type = RoadType::kUnknown;
  Weather weather = Weather::kUnknown;
  std::optional<double> visibility_m;  // meteorological visibility estimate
  Traffic traffic = Traffic::kUnknown;
  Light light = Light::kUnknown;
  std::optional<int> lanes;           // lanes visible in our direction
  std::optional<bool> lane_markings;  // markings found
  std::optional<int> vehicles_ahead;
  std::optional<int> pedestrians;

  // True when nothing about the weather or road is known (no camera, no scene).
  bool Empty() const {
    return road_type == RoadType::kUnknown && weather == Weather::kUnknown && !visibility_m &&
           traffic == Traffic::kUnknown;
  }
  bool operator==(const SceneFacts&) const = default;
};

// Fixed-wording description: the same facts always give the same words,
// e.g. "urban road, moderate traffic, light rain, visibility about 150 m".
std::string Describe(const SceneFacts& facts);

// "about 60 m": visibility rounded coarsely (10 m below 100 m, 50 m below
// 1 km, else 100 m) so small estimate jitter does not change what is said.
std::string VisibilityWords(double metres);

// The car's own signals: how the driver (or the car) set the wipers and the
// lights, and the outside thermometer. Each is optional: absent means the
// car does not report it (unknown), never "off". The scene belief takes them
// as evidence on the weather (agent/scene_belief.hpp, docs/belief.md).
enum class Wipers { kOff, kIntermittent, kLow, kHigh };  // how fast they wipe
std::string_view ToString(Wipers v);
// "off", "intermittent" (also "int", "auto": the slowest setting, or a rain
// sensor's), "low", "high" (also "fast"); false for other words.
bool ParseWipers(std::string_view s, Wipers* out);

struct CarSignals {
  std::optional<Wipers> wipers;          // what the wipers are doing now
  std::optional<bool> wipers_auto;       // a rain sensor runs them (no driver to forget)
  std::optional<bool> headlights;        // dipped or main beam on (not daytime running lights)
  std::optional<bool> fog_lights;        // front or rear fog lights on
  std::optional<double> outside_temp_c;  // outside air temperature, deg C
  bool Any() const { return wipers || wipers_auto || headlights || fog_lights || outside_temp_c; }
  bool operator==(const CarSignals&) const = default;
};

struct Telemetry {
  double speed_mph = 0;                   // current speed
  std::optional<double> set_speed_mph;    // ACC set speed, when ACC is engaged
  std::optional<double> speed_limit_mph;  // posted limit of the current road
  RoadType road_type = RoadType::kUnknown;
  std::string edge;          // map anchor: SUMO edge id
  int lane = 0;              // 0 = the rightmost lane (SUMO's numbering)
  std::optional<int> lanes;  // lanes in our direction here, when known
  double pos_m = 0;          // position along the edge
  int gap = 2;               // following distance setting 1..4
  bool lane_keeping = true;
  double time_s = 0;  // simulation / session time
  bool valid = true;  // false when the source is stale or dead
  // The car's own signals; JSON: flat fields, each omitted when unknown.
  CarSignals signals;
  bool operator==(const Telemetry&) const = default;
};

void to_json(nlohmann::json& j, const SceneFacts& f);
void to_json(nlohmann::json& j, const Telemetry& t);
// Writes the known signals into j (an object): "wipers", "wipers_auto",
// "headlights", "fog_lights", "outside_temp_c"; unknown ones are left out.
void AddSignalsJson(const CarSignals& s, nlohmann::json* j);

// Parse JSON into facts, starting from *base (fields absent in j keep their
// value in base: the replay "carries over" semantics). Unknown enum words,
// wrong types or out-of-range numbers give kInvalidArgument naming the field.
Status SceneFactsFromJson(const nlohmann::json& j, SceneFacts* base);
// The car's signals ride in the telemetry's own object (a null field makes
// that signal unknown again).
Status TelemetryFromJson(const nlohmann::json& j, Telemetry* base);
Status CarSignalsFromJson(const nlohmann::json& j, CarSignals* base);

}  // namespace scadas
