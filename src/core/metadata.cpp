#include <cmath>
#include <nlohmann/json.hpp>

#include "scadas/core/adas_functions.hpp"
#include "scadas/core/refiner.hpp"

namespace scadas {
namespace {

constexpr std::pair<Intent, std::string_view> kIntentNames[] = {
    {Intent::kRecommendSpeed, "recommend_speed"},
    {Intent::kSetSpeed, "set_speed"},
    {Intent::kAdjustSpeed, "adjust_speed"},
    {Intent::kSetFollowingDistance, "set_following_distance"},
    {Intent::kSetLaneKeeping, "set_lane_keeping"},
    {Intent::kCallFunction, "call_function"},
    {Intent::kQueryScene, "query_scene"},
    {Intent::kQueryStatus, "query_status"},
    {Intent::kAuditHistory, "audit_history"},
    {Intent::kConfirm, "confirm"},
    {Intent::kReject, "reject"},
    {Intent::kModify, "modify"},
    {Intent::kExplain, "explain"},
    {Intent::kUnknown, "unknown"},
};

}  // namespace

std::string_view ToString(Intent i) {
  for (const auto& [intent, name] : kIntentNames) {
    if (intent == i) return name;
  }
  return "unknown";
}

bool ParseIntent(std::string_view s, Intent* out) {
  for (const auto& [intent, name] : kIntentNames) {
    if (name == s) {
      *out = intent;
      return true;
    }
  }
  return false;
}

std::string IntentName(const Metadata& m) {
  if (m.intent == Intent::kCallFunction && m.slots.function) return *m.slots.function;
  return std::string(ToString(m.intent));
}

void to_json(nlohmann::json& j, const Metadata& m) {
  nlohmann::json slots = nlohmann::json::object();
  const Slots& s = m.slots;
  if (s.speed) slots["speed"] = *s.speed;
  if (s.delta) slots["delta"] = *s.delta;
  if (s.gap) slots["gap"] = *s.gap;
  if (s.gap_delta) slots["gap_delta"] = *s.gap_delta;
  if (s.enabled) slots["enabled"] = *s.enabled;
  if (s.unit) slots["unit"] = *s.unit;
  if (s.topic) slots["topic"] = *s.topic;
  if (s.weather) slots["weather"] = ToString(*s.weather);
  if (s.here) slots["here"] = true;
  for (const auto& [name, value] : s.choices) slots[name] = value;
  j = nlohmann::json{{"intent", IntentName(m)},
                     {"slots", slots},
                     {"sensing_required", m.sensing_required},
                     {"vision_required", m.vision_required},
                     {"actuation_required", m.actuation_required},
                     {"memory_required", m.memory_required}};
  if (m.clarification) j["clarification"] = *m.clarification;
}

Status MetadataFromJson(const nlohmann::json& j, Metadata* out) {
  if (!j.is_object()) return Status::InvalidArgument("metadata must be a JSON object");
  Metadata m;
  // A function of the table asked for by name: "intent": "change_lane".
  const AdasFunctionSpec* called = nullptr;
  if (j.contains("intent") && j["intent"].is_string()) {
    called = FindAdasFunction(j["intent"].get<std::string>());
    if (called != nullptr && called->intent != Intent::kCallFunction) called = nullptr;
  }
  if (called != nullptr) {
    m.intent = Intent::kCallFunction;
    m.slots.function = called->name;
  } else if (!j.contains("intent") || !j["intent"].is_string() ||
             !ParseIntent(j["intent"].get<std::string>(), &m.intent)) {
    return Status::InvalidArgument("metadata has no known 'intent': " +
                                   (j.contains("intent") ? j["intent"].dump() : "missing"));
  }
  auto flag = [&j](const char* key, bool* dst) -> Status {
    if (!j.contains(key)) return Status::Ok();
    if (!j[key].is_boolean()) {
      return Status::InvalidArgument(std::string("metadata '") + key + "' must be true or false");
    }
    *dst = j[key].get<bool>();
    return Status::Ok();
  };
  for (auto [key, dst] : {std::pair{"sensing_required", &m.sensing_required},
                          std::pair{"vision_required", &m.vision_required},
                          std::pair{"actuation_required", &m.actuation_required},
                          std::pair{"memory_required", &m.memory_required}}) {
    if (Status s = flag(key, dst); !s.ok()) return s;
  }
  if (j.contains("slots") && !j["slots"].is_null()) {
    const auto& s = j["slots"];
    if (!s.is_object()) return Status::InvalidArgument("metadata 'slots' must be an object");
    auto number = [&s](const char* key) -> Result<std::optional<double>> {
      if (!s.contains(key) || s[key].is_null()) return std::optional<double>();
      if (!s[key].is_number()) {
        return Status::InvalidArgument(std::string("slot '") + key + "' must be a number");
      }
      return std::optional<double>(s[key].get<double>());
    };
    auto speed = number("speed");
    if (!speed.ok()) return speed.status();
    m.slots.speed = *speed;
    auto delta = number("delta");
    if (!delta.ok()) return delta.status();
    m.slots.delta = *delta;
    // Gap slots are whole numbers; a model's 1e300 must be refused here, as
    // converting it to int would be undefined. The bound is wide (the local
    // refiner reads numbers of up to six digits and its metadata must round-
    // trip); the guard judges the real range.
    constexpr double kMaxGapSlot = 1e6;
    auto whole = [&number](const char* key) -> Result<std::optional<int>> {
      auto v = number(key);
      if (!v.ok()) return v.status();
      if (!*v) return std::optional<int>();
      if (!(std::fabs(**v) <= kMaxGapSlot)) {
        return Status::InvalidArgument(std::string("slot '") + key +
                                       "' must be between -1000000 and 1000000");
      }
      return std::optional<int>(static_cast<int>(std::lround(**v)));
    };
    auto gap = whole("gap");
    if (!gap.ok()) return gap.status();
    m.slots.gap = *gap;
    auto gap_delta = whole("gap_delta");
    if (!gap_delta.ok()) return gap_delta.status();
    m.slots.gap_delta = *gap_delta;
    if (s.contains("enabled") && !s["enabled"].is_null()) {
      if (!s["enabled"].is_boolean()) {
        return Status::InvalidArgument("slot 'enabled' must be true or false");
      }
      m.slots.enabled = s["enabled"].get<bool>();
    }
    if (s.contains("unit") && s["unit"].is_string()) m.slots.unit = s["unit"].get<std::string>();
    if (s.contains("topic") && s["topic"].is_string())
      m.slots.topic = s["topic"].get<std::string>();
    if (s.contains("weather") && s["weather"].is_string()) {
      Weather w;
      if (ParseWeather(s["weather"].get<std::string>(), &w)) m.slots.weather = w;
    }
    if (s.contains("here") && s["here"].is_boolean()) m.slots.here = s["here"].get<bool>();
    if (called != nullptr) {
      for (const AdasArgument& a : called->arguments) {
        if (!s.contains(a.name) || s[a.name].is_null()) continue;
        if (!s[a.name].is_string()) {
          return Status::InvalidArgument("slot '" + a.name + "' must be a string");
        }
        m.slots.choices[a.name] = s[a.name].get<std::string>();
      }
    }
  }
  if (j.contains("clarification") && j["clarification"].is_string()) {
    m.clarification = j["clarification"].get<std::string>();
  }
  *out = std::move(m);
  return Status::Ok();
}

}  // namespace scadas
