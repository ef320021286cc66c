#include "scadas/core/scene.hpp"

#include <cmath>
#include <nlohmann/json.hpp>

#include "scadas/core/road_conditions.hpp"

namespace scadas {
namespace {

template <typename E>
struct Spelling {
  std::string_view word;
  E value;
};

constexpr Spelling<RoadType> kRoadWords[] = {
    {"highway", RoadType::kHighway},  {"freeway", RoadType::kHighway},
    {"motorway", RoadType::kHighway}, {"urban", RoadType::kUrban},
    {"city", RoadType::kUrban},       {"downtown", RoadType::kUrban},
    {"unknown", RoadType::kUnknown}};
constexpr Spelling<Traffic> kTrafficWords[] = {
    {"light", Traffic::kLight},       {"none", Traffic::kLight},      {"free", Traffic::kLight},
    {"moderate", Traffic::kModerate}, {"medium", Traffic::kModerate}, {"heavy", Traffic::kHeavy},
    {"dense", Traffic::kHeavy},       {"unknown", Traffic::kUnknown}};
constexpr Spelling<Wipers> kWiperWords[] = {
    {"off", Wipers::kOff},          {"intermittent", Wipers::kIntermittent},
    {"int", Wipers::kIntermittent}, {"auto", Wipers::kIntermittent},
    {"low", Wipers::kLow},          {"high", Wipers::kHigh},
    {"fast", Wipers::kHigh}};

template <typename E, size_t N>
bool ParseWord(const Spelling<E> (&table)[N], std::string_view s, E* out) {
  for (const auto& w : table) {
    if (w.word == s) {
      *out = w.value;
      return true;
    }
  }
  return false;
}

// A row's word or one of its synonyms; "unknown" is `unknown`.
template <typename Row, typename E>
bool ParseRow(const std::vector<Row>& table, E Row::*value, std::string_view s, E unknown, E* out) {
  for (const Row& r : table) {
    bool hit = r.word == s;
    for (std::string_view w : r.synonyms) hit = hit || w == s;
    if (hit) {
      *out = r.*value;
      return true;
    }
  }
  if (s != "unknown") return false;
  *out = unknown;
  return true;
}

template <typename E>
Status ReadEnum(const nlohmann::json& j, const char* key, bool (*parse)(std::string_view, E*),
                E* out) {
  if (!j.contains(key)) return Status::Ok();
  const auto& v = j.at(key);
  if (v.is_null()) return Status::Ok();
  if (!v.is_string() || !parse(v.get_ref<const std::string&>(), out)) {
    return Status::InvalidArgument(std::string("field '") + key + "' has an unknown value " +
                                   v.dump());
  }
  return Status::Ok();
}

Status ReadNumber(const nlohmann::json& j, const char* key, double lo, double hi,
                  std::optional<double>* out) {
  if (!j.contains(key)) return Status::Ok();
  const auto& v = j.at(key);
  if (v.is_null()) {
    out->reset();
    return Status::Ok();
  }
  if (!v.is_number()) {
    return Status::InvalidArgument(std::string("field '") + key + "' must be a number, got " +
                                   v.dump());
  }
  double d = v.get<double>();
  if (!std::isfinite(d) || d < lo || d > hi) {
    return Status::InvalidArgument(std::string("field '") + key + "' is out of range: " + v.dump());
  }
  *out = d;
  return Status::Ok();
}

Status ReadInt(const nlohmann::json& j, const char* key, int lo, int hi, std::optional<int>* out) {
  std::optional<double> d;
  if (Status s = ReadNumber(j, key, lo, hi, &d); !s.ok()) return s;
  if (d) *out = static_cast<int>(std::lround(*d));
  return Status::Ok();
}

Status ReadBool(const nlohmann::json& j, const char* key, std::optional<bool>* out) {
  if (!j.contains(key)) return Status::Ok();
  if (j.at(key).is_null()) {
    out->reset();
    return Status::Ok();
  }
  if (!j.at(key).is_boolean()) {
    return Status::InvalidArgument(std::string("field '") + key + "' must be true or false");
  }
  *out = j.at(key).get<bool>();
  return Status::Ok();
}

}  // namespace

std::string_view ToString(RoadType v) {
  switch (v) {
    case RoadType::kHighway:
      return "highway";
    case RoadType::kUrban:
      return "urban";
    default:
      return "unknown";
  }
}
std::string_view ToString(Weather v) {
  const WeatherRow* r = FindWeather(v);
  return r ? r->word : "unknown";
}
std::string_view ToString(Light v) {
  const LightRow* r = FindLight(v);
  return r ? r->word : "unknown";
}
std::string_view ToString(Traffic v) {
  switch (v) {
    case Traffic::kLight:
      return "light";
    case Traffic::kModerate:
      return "moderate";
    case Traffic::kHeavy:
      return "heavy";
    default:
      return "unknown";
  }
}

std::string_view ToString(Wipers v) {
  switch (v) {
    case Wipers::kIntermittent:
      return "intermittent";
    case Wipers::kLow:
      return "low";
    case Wipers::kHigh:
      return "high";
    default:
      return "off";
  }
}
bool ParseWipers(std::string_view s, Wipers* out) { return ParseWord(kWiperWords, s, out); }

bool ParseRoadType(std::string_view s, RoadType* out) { return ParseWord(kRoadWords, s, out); }
bool ParseWeather(std::string_view s, Weather* out) {
  return ParseRow(WeatherTable(), &WeatherRow::weather, s, Weather::kUnknown, out);
}
bool ParseLight(std::string_view s, Light* out) {
  return ParseRow(LightTable(), &LightRow::light, s, Light::kUnknown, out);
}
bool ParseTraffic(std::string_view s, Traffic* out) { return ParseWord(kTrafficWords, s, out); }

std::string VisibilityWords(double m) {
  double step = m < 100 ? 10 : m < 1000 ? 50 : 100;
  return "about " + std::to_string(std::lround(m / step) * static_cast<long>(step)) + " m";
}

std::string Describe(const SceneFacts& f) {
  std::string out;
  auto add = [&out](std::string_view part) {
    if (!out.empty()) out += ", ";
    out += part;
  };
  switch (f.road_type) {
    case RoadType::kHighway:
      add("highway");
      break;
    case RoadType::kUrban:
      add("urban road");
      break;
    default:
      add("road of unknown type");
      break;
  }
  if (f.traffic != Traffic::kUnknown) add(std::string(ToString(f.traffic)) + " traffic");
  if (const WeatherRow* w = FindWeather(f.weather)) add(w->word);
  if (const LightRow* l = FindLight(f.light); l && !l->described.empty()) add(l->described);
  if (f.visibility_m) {
    add("visibility " + VisibilityWords(*f.visibility_m));
  }
  if (f.pedestrians && *f.pedestrians > 0) {
    add(*f.pedestrians == 1 ? "a pedestrian in view"
                            : std::to_string(*f.pedestrians) + " pedestrians in view");
  }
  return out;
}

void to_json(nlohmann::json& j, const SceneFacts& f) {
  j = nlohmann::json{{"road_type", ToString(f.road_type)},
                     {"weather", ToString(f.weather)},
                     {"traffic", ToString(f.traffic)},
                     {"light", ToString(f.light)}};
  j["visibility_m"] = f.visibility_m ? nlohmann::json(*f.visibility_m) : nlohmann::json();
  if (f.lanes) j["lanes"] = *f.lanes;
  if (f.lane_markings) j["lane_markings"] = *f.lane_markings;
  if (f.vehicles_ahead) j["vehicles_ahead"] = *f.vehicles_ahead;
  if (f.pedestrians) j["pedestrians"] = *f.pedestrians;
}

void to_json(nlohmann::json& j, const Telemetry& t) {
  j = nlohmann::json{{"speed_mph", t.speed_mph},
                     {"road_type", ToString(t.road_type)},
                     {"edge", t.edge},
                     {"lane", t.lane},
                     {"pos_m", t.pos_m},
                     {"gap", t.gap},
                     {"lane_keeping", t.lane_keeping},
                     {"time_s", t.time_s},
                     {"valid", t.valid}};
  j["set_speed_mph"] = t.set_speed_mph ? nlohmann::json(*t.set_speed_mph) : nlohmann::json();
  j["speed_limit_mph"] = t.speed_limit_mph ? nlohmann::json(*t.speed_limit_mph) : nlohmann::json();
  if (t.lanes) j["lanes"] = *t.lanes;
  AddSignalsJson(t.signals, &j);
}

void AddSignalsJson(const CarSignals& s, nlohmann::json* j) {
  if (s.wipers) (*j)["wipers"] = ToString(*s.wipers);
  if (s.wipers_auto) (*j)["wipers_auto"] = *s.wipers_auto;
  if (s.headlights) (*j)["headlights"] = *s.headlights;
  if (s.fog_lights) (*j)["fog_lights"] = *s.fog_lights;
  if (s.outside_temp_c) (*j)["outside_temp_c"] = *s.outside_temp_c;
}

Status CarSignalsFromJson(const nlohmann::json& j, CarSignals* c) {
  if (!j.is_object()) return Status::InvalidArgument("the car's signals must be a JSON object");
  Status s;
  if (j.contains("wipers")) {
    const nlohmann::json& v = j["wipers"];
    Wipers w;
    if (v.is_null()) {
      c->wipers.reset();
    } else if (!v.is_string() || !ParseWipers(v.get_ref<const std::string&>(), &w)) {
      return Status::InvalidArgument("field 'wipers' has an unknown value " + v.dump() +
                                     " (expected off, intermittent, low or high)");
    } else {
      c->wipers = w;
    }
  }
  if (s = ReadBool(j, "wipers_auto", &c->wipers_auto); !s.ok()) return s;
  if (s = ReadBool(j, "headlights", &c->headlights); !s.ok()) return s;
  if (s = ReadBool(j, "fog_lights", &c->fog_lights); !s.ok()) return s;
  // The coldest and hottest air a car's thermometer reads on Earth's roads.
  if (s = ReadNumber(j, "outside_temp_c", -60, 60, &c->outside_temp_c); !s.ok()) return s;
  return Status::Ok();
}

Status SceneFactsFromJson(const nlohmann::json& j, SceneFacts* f) {
  if (!j.is_object()) return Status::InvalidArgument("'scene' must be a JSON object");
  Status s;
  if (s = ReadEnum(j, "road_type", &ParseRoadType, &f->road_type); !s.ok()) return s;
  if (s = ReadEnum(j, "weather", &ParseWeather, &f->weather); !s.ok()) return s;
  if (s = ReadEnum(j, "traffic", &ParseTraffic, &f->traffic); !s.ok()) return s;
  if (s = ReadEnum(j, "light", &ParseLight, &f->light); !s.ok()) return s;
  if (s = ReadNumber(j, "visibility_m", 0, 100000, &f->visibility_m); !s.ok()) return s;
  if (s = ReadInt(j, "lanes", 0, 16, &f->lanes); !s.ok()) return s;
  if (s = ReadBool(j, "lane_markings", &f->lane_markings); !s.ok()) return s;
  if (s = ReadInt(j, "vehicles_ahead", 0, 1000, &f->vehicles_ahead); !s.ok()) return s;
  if (s = ReadInt(j, "pedestrians", 0, 1000, &f->pedestrians); !s.ok()) return s;
  return Status::Ok();
}

Status TelemetryFromJson(const nlohmann::json& j, Telemetry* t) {
  if (!j.is_object()) return Status::InvalidArgument("'telemetry' must be a JSON object");
  Status s;
  std::optional<double> d;
  if (s = ReadNumber(j, "speed_mph", 0, 250, &d); !s.ok()) return s;
  if (d) t->speed_mph = *d;
  if (s = ReadNumber(j, "set_speed_mph", 0, 250, &t->set_speed_mph); !s.ok()) return s;
  if (s = ReadNumber(j, "speed_limit_mph", 5, 150, &t->speed_limit_mph); !s.ok()) return s;
  if (s = ReadEnum(j, "road_type", &ParseRoadType, &t->road_type); !s.ok()) return s;
  if (j.contains("edge")) {
    if (!j["edge"].is_string()) return Status::InvalidArgument("field 'edge' must be a string");
    t->edge = j["edge"].get<std::string>();
  }
  std::optional<int> i;
  if (s = ReadInt(j, "lane", 0, 64, &i); !s.ok()) return s;
  if (i) t->lane = *i;
  if (s = ReadInt(j, "lanes", 1, 64, &t->lanes); !s.ok()) return s;
  i.reset();
  if (s = ReadInt(j, "gap", 1, 4, &i); !s.ok()) return s;
  if (i) t->gap = *i;
  d.reset();
  if (s = ReadNumber(j, "pos_m", -1e7, 1e7, &d); !s.ok()) return s;
  if (d) t->pos_m = *d;
  d.reset();
  if (s = ReadNumber(j, "time_s", 0, 1e9, &d); !s.ok()) return s;
  if (d) t->time_s = *d;
  std::optional<bool> b;
  if (s = ReadBool(j, "lane_keeping", &b); !s.ok()) return s;
  if (b) t->lane_keeping = *b;
  return CarSignalsFromJson(j, &t->signals);
}

}  // namespace scadas
