// The simulator link's messages as plain values: what the agent's side
// (SumoVehicle) and the bridge's side (SimBridge) decode from ZeroMQ frames,
// exposed as pure functions so tests and fuzzers feed them bytes directly.
//
//   PUB  ["telemetry", json]  |  ["frame", json header, jpeg bytes]
//   REQ  {"id", "name", "arguments"}  ->  REP {"id", "ok", "applied" | "error"}
//
// None of these throws, whatever the bytes: anything malformed is a Status
// naming what is wrong, so a peer sending garbage is refused, never trusted
// and never a crash.
#pragma once

#include <nlohmann/json.hpp>
#include <string>
#include <string_view>
#include <vector>

#include "scadas/core/function_call.hpp"
#include "scadas/core/scene.hpp"
#include "scadas/core/status.hpp"

namespace scadas {

struct BridgeMessage {
  enum class Kind { kTelemetry, kFrame };
  Kind kind = Kind::kTelemetry;
  nlohmann::json header;  // the telemetry message, or the frame's header; always an object
  std::string jpeg;       // the frame's bytes (frames only)
};

// One multipart message from the PUB socket. kInvalidArgument for an unknown
// topic, a wrong part count, or a JSON part that is not an object.
Result<BridgeMessage> DecodeBridgeMessage(const std::vector<std::string>& parts);

// A telemetry message as the agent may use it: kUnavailable with the bridge's
// own words when it is marked invalid (SUMO died, ego not in the network) or
// carries no "valid": true; kInvalidArgument when a field is malformed.
Result<Telemetry> DecodeTelemetry(const nlohmann::json& message);

// A command request {"id", "name", "arguments"} as the bridge's REP socket
// receives it. `*id` (when given) receives the requester's id, null when
// absent, even when the rest is malformed, so the answer can echo it.
Result<FunctionCall> DecodeCommandRequest(std::string_view body, nlohmann::json* id);

// The bridge's answer to command `expected_id`. kInvalidArgument when it is
// not JSON, not an object, answers another id, or has a non-boolean "ok";
// ok=false carries the bridge's "error" (or a generic refusal).
struct CommandAck {
  bool ok = false;
  std::string error;
  nlohmann::json applied;
  double sim_time_s = 0;  // simulation time when the bridge applied it
};
Result<CommandAck> DecodeCommandAck(std::string_view body, long expected_id);

}  // namespace scadas
