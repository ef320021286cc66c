// The ADAS functions as one table: everything the modules need to know about
// a function lives in its row (src/core/adas_functions.cpp).
//
// A row holds the function's name and tool description, its arguments
// (types, units, schema bounds), the road's bounds beyond the schema, how a
// proposal, a confirmation and the page's question are worded, the words the
// local refiner hears it by (for functions asked for by name, see
// Intent::kCallFunction), and how a vehicle applies it (the state it changes
// and the telemetry fields that state is published in).
//
// Readers: the guard (ValidateFunctionCall), the refiners, both actuators,
// both responders, the SUMO bridge and the virtual car, and the server, which
// sends the page the question to show. prompts/tools.json is the table's
// AdasToolSchemas(), checked by guard_test.
#pragma once

#include <map>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "scadas/core/function_call.hpp"
#include "scadas/core/metadata.hpp"
#include "scadas/core/scene.hpp"
#include "scadas/core/status.hpp"
#include "scadas/core/units.hpp"

namespace scadas {

// One argument of a function, as its JSON schema says it.
struct AdasArgument {
  std::string name;  // "speed", "gap", ...
  std::string type;  // JSON-schema type: "number", "integer", "boolean", "string"
  std::string unit;  // "mph", or "" for a unitless setting
  std::optional<double> minimum;
  std::optional<double> maximum;
  // For a "string" argument: its values, each with the words a driver picks
  // it by ("left": {"left", "passing"}); the schema's enum is their keys.
  std::vector<std::pair<std::string, std::vector<std::string>>> choices;
  std::string description;
};

// Words about one call, in the driver's units.
using CallWords = std::string (*)(const FunctionCall& call, Units units);

struct AdasFunctionSpec {
  std::string name;         // the name on the wire and in prompts/tools.json
  std::string description;  // the tool's description
  std::vector<AdasArgument> arguments;
  // The intent a refiner gives a direct request for it: a dedicated one for
  // the original three, Intent::kCallFunction for a function asked for by
  // name and choice (its arguments in Slots::choices).
  Intent intent = Intent::kCallFunction;

  // The local refiner, for kCallFunction rows: any of these names the
  // function ("change lanes"); with no choice word heard, it asks `clarify`.
  std::vector<std::string> request_words;
  std::string clarify;

  // "set the speed to 40 MPH": follows "I'll " in a proposal and "I suggested
  // to " in an explanation.
  CallWords describe = nullptr;
  CallWords done = nullptr;           // "Speed has been set to 40 MPH.", said after the ack
  CallWords page_question = nullptr;  // "Set speed to 40 mph?", the page's proposal line
  CallWords refined = nullptr;        // "Move to the left lane.", the refiner's restatement

  // The road's bounds beyond the schema (nullptr: none). kOutOfRange with a
  // reason a driver understands.
  Status (*check_road)(const FunctionCall& call, const Telemetry& t) = nullptr;
  // The vehicle state the call sets: writes it into *t and returns the
  // telemetry fields it set ({"set_speed_mph": 40}); the virtual car keeps
  // *t, the SUMO bridge carries each field out through TraCI.
  nlohmann::json (*apply)(const FunctionCall& call, Telemetry* t) = nullptr;
};

// Every function, in the order of prompts/tools.json.
const std::vector<AdasFunctionSpec>& AdasFunctions();
// The row of `name`, or nullptr for a function that does not exist.
const AdasFunctionSpec* FindAdasFunction(std::string_view name);

// The OpenAI "tools" array built from the table (what prompts/tools.json
// holds), built once.
const nlohmann::json& AdasToolSchemas();

// The row's words for a call; a call of no known function gets the generic
// "run NAME" / "Done." / "NAME {args}?".
std::string DescribeCall(const FunctionCall& call, Units units);
std::string DoneSentence(const FunctionCall& call, Units units);
std::string PageQuestion(const FunctionCall& call, Units units);

// The call a kCallFunction request means: its function and its choices as
// arguments; kInvalidArgument when the slots do not name a kCallFunction row
// or leave one of its arguments out.
Result<FunctionCall> CallFromSlots(const Slots& slots);

}  // namespace scadas
