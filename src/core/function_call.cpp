#include "scadas/core/function_call.hpp"

#include <algorithm>
#include <cmath>

#include "scadas/core/adas_functions.hpp"
#include "scadas/core/road_conditions.hpp"

namespace scadas {

namespace {

// A JSON-schema subset, enough for the tool schemas: object with properties,
// required, additionalProperties:false; number / integer / boolean / string
// with minimum, maximum and enum.
Status CheckValue(const std::string& path, const nlohmann::json& schema, const nlohmann::json& v) {
  const std::string type = schema.value("type", "");
  if (type == "number") {
    if (!v.is_number()) return Status::InvalidArgument(path + " must be a number, got " + v.dump());
  } else if (type == "integer") {
    bool integral = v.is_number_integer() ||
                    (v.is_number_float() && std::floor(v.get<double>()) == v.get<double>());
    if (!integral) {
      return Status::InvalidArgument(path + " must be an integer, got " + v.dump());
    }
  } else if (type == "boolean") {
    if (!v.is_boolean())
      return Status::InvalidArgument(path + " must be true or false, got " + v.dump());
  } else if (type == "string") {
    if (!v.is_string()) return Status::InvalidArgument(path + " must be a string, got " + v.dump());
  } else if (type == "object") {
    if (!v.is_object())
      return Status::InvalidArgument(path + " must be an object, got " + v.dump());
    const auto props = schema.value("properties", nlohmann::json::object());
    for (const auto& req : schema.value("required", nlohmann::json::array())) {
      if (!v.contains(req.get<std::string>())) {
        return Status::InvalidArgument(path + " is missing '" + req.get<std::string>() + "'");
      }
    }
    for (const auto& [key, val] : v.items()) {
      if (!props.contains(key)) {
        if (schema.value("additionalProperties", true)) continue;
        return Status::InvalidArgument(path + " has an unexpected argument '" + key + "'");
      }
      if (Status s = CheckValue(path + "." + key, props[key], val); !s.ok()) return s;
    }
    return Status::Ok();
  }
  if (v.is_number()) {
    double d = v.get<double>();
    if (!std::isfinite(d)) return Status::InvalidArgument(path + " is not a finite number");
    if (schema.contains("minimum") && d < schema["minimum"].get<double>()) {
      return Status::OutOfRange(path + " = " + v.dump() + " is below the minimum " +
                                schema["minimum"].dump());
    }
    if (schema.contains("maximum") && d > schema["maximum"].get<double>()) {
      return Status::OutOfRange(path + " = " + v.dump() + " is above the maximum " +
                                schema["maximum"].dump());
    }
  }
  if (schema.contains("enum")) {
    const auto& e = schema["enum"];
    if (std::find(e.begin(), e.end(), v) == e.end()) {
      return Status::InvalidArgument(path + " = " + v.dump() + " is not one of " + e.dump());
    }
  }
  return Status::Ok();
}

const nlohmann::json* FindSchema(const std::string& name) {
  for (const auto& tool : AdasToolSchemas()) {
    if (tool["function"]["name"] == name) return &tool["function"]["parameters"];
  }
  return nullptr;
}

}  // namespace

void to_json(nlohmann::json& j, const FunctionCall& c) {
  j = nlohmann::json{{"name", c.name}, {"arguments", c.arguments}};
}

void to_json(nlohmann::json& j, const CommandResult& r) {
  j = nlohmann::json{{"name", r.call.name}, {"arguments", r.call.arguments}, {"ok", r.ok}};
  j["error"] = r.ok ? nlohmann::json() : nlohmann::json(r.error);
  if (r.reached_mph) j["reached_mph"] = *r.reached_mph;
}

Result<FunctionCall> FunctionCallFromJson(const nlohmann::json& j) {
  if (!j.is_object()) return Status::InvalidArgument("function call must be a JSON object");
  if (!j.contains("name") || !j["name"].is_string()) {
    return Status::InvalidArgument("function call has no string 'name'");
  }
  FunctionCall call{j["name"].get<std::string>(), nlohmann::json::object()};
  if (j.contains("arguments")) {
    const auto& a = j["arguments"];
    if (a.is_string()) {
      auto parsed =
          nlohmann::json::parse(a.get<std::string>(), nullptr, /*allow_exceptions=*/false);
      if (parsed.is_discarded()) {
        return Status::InvalidArgument("function call arguments are not valid JSON: " + a.dump());
      }
      call.arguments = std::move(parsed);
    } else {
      call.arguments = a;
    }
    if (!call.arguments.is_object()) {
      return Status::InvalidArgument("function call arguments must be an object");
    }
  }
  return call;
}

std::string_view ToString(AdasFunction f) {
  switch (f) {
    case AdasFunction::kSetSpeed:
      return "set_speed";
    case AdasFunction::kSetFollowingDistance:
      return "set_following_distance";
    case AdasFunction::kSetLaneKeeping:
      return "set_lane_keeping";
  }
  return "";
}

std::optional<AdasFunction> ParseAdasFunction(std::string_view name) {
  for (AdasFunction f : {AdasFunction::kSetSpeed, AdasFunction::kSetFollowingDistance,
                         AdasFunction::kSetLaneKeeping}) {
    if (name == ToString(f)) return f;
  }
  return std::nullopt;
}

std::optional<double> SpeedArgument(const FunctionCall& call) {
  if (!call.Is(AdasFunction::kSetSpeed) || !call.arguments.is_object()) return std::nullopt;
  const auto speed = call.arguments.find("speed");
  if (speed == call.arguments.end() || !speed->is_number()) return std::nullopt;
  return speed->get<double>();
}

FunctionCall SetSpeedCall(double mph) {
  const std::string name(ToString(AdasFunction::kSetSpeed));
  double whole = std::round(mph);
  if (std::abs(mph - whole) < 1e-9) return {name, {{"speed", static_cast<long>(whole)}}};
  return {name, {{"speed", mph}}};
}

double MaxAllowedSpeedMph(const Telemetry& t) {
  double limit = t.speed_limit_mph.value_or(kAbsoluteMaxSpeedMph);
  return std::min(limit + kSpeedMarginOverLimitMph, kAbsoluteMaxSpeedMph);
}

Status ValidateFunctionCall(const FunctionCall& call, const Telemetry& t) {
  const nlohmann::json* schema = FindSchema(call.name);
  if (schema == nullptr) {
    return Status::InvalidArgument("unknown function '" + call.name + "'");
  }
  // The road's bounds first: "90 is above the 40 allowed here" says more
  // than the schema's absolute maximum.
  const AdasFunctionSpec* f = FindAdasFunction(call.name);
  if (f->check_road != nullptr) {
    if (Status s = f->check_road(call, t); !s.ok()) return s;
  }
  if (Status s = CheckValue(call.name, *schema, call.arguments); !s.ok()) return s;
  return Status::Ok();
}

// Below this visibility the plausibility floor stands aside (the SSD at
// 27 mph, half of a 55 mph flow, is about 60 m; 300 m leaves room for doubt).
constexpr double kFloorMinVisibilityM = 300;

Status CheckSpeedPlausible(const FunctionCall& call, const Telemetry& t, const SceneFacts& scene) {
  const std::optional<double> given = SpeedArgument(call);
  if (!given) return Status::Ok();
  const bool highway = t.road_type == RoadType::kHighway || scene.road_type == RoadType::kHighway;
  // Only where the driver can see far: in low visibility or at night a slow
  // set speed is the policy's own answer, not an outlier.
  const bool sees_far = (!scene.visibility_m || *scene.visibility_m >= kFloorMinVisibilityM) &&
                        scene.light != Light::kNight;
  // A slippery or veiled road (rain, fog, snow: the table's rows) wants a
  // slow speed of its own.
  const WeatherRow* row = FindWeather(scene.weather);
  const bool dry_open = !row || (!row->Slippery() && !row->veils_view);
  const bool clear = dry_open && scene.traffic != Traffic::kHeavy && sees_far;
  if (!highway || !clear || t.speed_mph < kFlowingTrafficMph) return Status::Ok();
  const double traffic = std::min(t.speed_mph, t.speed_limit_mph.value_or(t.speed_mph));
  const double floor = std::ceil(kMinFractionOfTrafficSpeed * traffic);
  const double speed = *given;
  if (speed >= floor) return Status::Ok();
  return Status::FailedPrecondition(
      std::to_string(std::lround(speed)) + " MPH is far below the " +
      std::to_string(std::lround(t.speed_mph)) +
      " MPH traffic is doing on this clear highway, and slowing that much here is dangerous, so "
      "I won't set it. I can set " +
      std::to_string(std::lround(floor)) + " MPH or more; to slow right down, brake yourself");
}

Status ValidateInScene(const FunctionCall& call, const Telemetry& t, const SceneFacts& scene) {
  if (Status s = ValidateFunctionCall(call, t); !s.ok()) return s;
  return CheckSpeedPlausible(call, t, scene);
}

}  // namespace scadas
