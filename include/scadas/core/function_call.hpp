// ADAS function calls and the guard every call passes before it reaches a vehicle.
//
// The functions are declared once, as rows of the table in
// adas_functions.hpp; prompts/tools.json is the table's tool schemas, checked
// against it by a test. Whatever produced a call (the local actuator or a
// model), ValidateFunctionCall checks it against that schema and against the
// road's bounds; nothing else decides whether a call is allowed.
#pragma once

#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <string_view>

#include "scadas/core/scene.hpp"
#include "scadas/core/status.hpp"

namespace scadas {

// The ADAS functions by name. A call keeps its name as text (a model may name
// a function that does not exist; the guard refuses it by name), so these are
// for code that asks which function a call is, and their spellings are the
// names on the wire, in prompts/tools.json and in files.
enum class AdasFunction { kSetSpeed, kSetFollowingDistance, kSetLaneKeeping };
std::string_view ToString(AdasFunction f);  // "set_speed", "set_following_distance", ...
std::optional<AdasFunction> ParseAdasFunction(std::string_view name);

struct FunctionCall {
  std::string name;
  nlohmann::json arguments = nlohmann::json::object();
  bool operator==(const FunctionCall&) const = default;
  bool Is(AdasFunction f) const { return name == ToString(f); }
};

// set_speed's "speed" (mph), or nullopt when `call` is another function or
// its speed is missing or not a number.
std::optional<double> SpeedArgument(const FunctionCall& call);

// The outcome of sending a validated call to the vehicle.
struct CommandResult {
  FunctionCall call;
  bool ok = false;
  std::string error;                  // set when !ok: why nothing was applied
  std::optional<double> reached_mph;  // the vehicle's speed once settled, if known
};

// set_speed{speed: mph}: a whole mph goes on the wire as an integer (40), a
// metric step as its exact mph (70 km/h: 43.4959...), so what is said, sent
// and read back are the same value.
FunctionCall SetSpeedCall(double mph);

void to_json(nlohmann::json& j, const FunctionCall& c);
void to_json(nlohmann::json& j, const CommandResult& r);

// Parse {"name": ..., "arguments": {...}} where arguments may also be a JSON
// string holding an object (OpenAI's tool_calls form). Malformed input gives
// kInvalidArgument saying what is wrong.
Result<FunctionCall> FunctionCallFromJson(const nlohmann::json& j);

// Hard speed bounds of the guard: never above the posted limit + 5 mph and
// never above 85 mph; never negative.
constexpr double kSpeedMarginOverLimitMph = 5;
constexpr double kAbsoluteMaxSpeedMph = 85;
double MaxAllowedSpeedMph(const Telemetry& t);

// Road bounds (the row's check_road: speed within 0..MaxAllowedSpeedMph, ...)
// then the schema check (known function, required arguments, types, schema
// min/max and enum, no extra arguments).
// kInvalidArgument for schema violations, kOutOfRange for bounds.
Status ValidateFunctionCall(const FunctionCall& call, const Telemetry& t);

// The plausibility floor: a set speed below half the traffic's speed (our
// own, capped at the limit) while the car flows at 40 MPH or more on a
// highway with no rain, fog or heavy traffic in view is no routine change
// (10 MPH among cars doing 65 invites a rear-end collision). It is refused
// with kFailedPrecondition saying why and what would be accepted. Slow
// speeds in fog, rain, jams or town are untouched.
constexpr double kMinFractionOfTrafficSpeed = 0.5;
constexpr double kFlowingTrafficMph = 40;
Status CheckSpeedPlausible(const FunctionCall& call, const Telemetry& t, const SceneFacts& scene);

// ValidateFunctionCall, then CheckSpeedPlausible: what every proposal and
// every command passes before the driver is asked or the car is changed.
Status ValidateInScene(const FunctionCall& call, const Telemetry& t, const SceneFacts& scene);

}  // namespace scadas
