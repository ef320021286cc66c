// The TraCI wire codec (private to sim/): bytes in, bytes or typed values out.
//
// Pure functions, no sockets, so tests and fuzzers can drive it on bytes
// alone. The layout is SUMO's (sumo.dlr.de/docs/TraCI/Protocol.html):
// big-endian integers and doubles; a message is an int32 total length
// (counting itself) followed by commands; a command is a ubyte length
// (counting itself) and a ubyte id, or, past 255 bytes, a 0 byte, an int32
// length (counting those 6 header bytes) and the id; a string is an int32
// length and its bytes.
//
// Encode* builds one whole message holding one command, ready to send.
// Decode* never reads past its input: truncated or malformed bytes are
// kInternal ("malformed TraCI reply: ..."); an error status from SUMO is
// kInvalidArgument with SUMO's text, "not implemented" is kUnimplemented.
#pragma once

#include <cstddef>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "scadas/core/status.hpp"

namespace scadas::sim {

struct Position2D {
  double x = 0, y = 0;
};

struct Leader {
  std::string id;
  double gap_m = 0;  // bumper to bumper, minus the follower's minGap
};

namespace traci {

struct Version {
  int api = 0;
  std::string sumo;
};

// A reply longer than this is taken as garbage, not as a reason to allocate it.
inline constexpr std::size_t kMaxMessageBytes = 64 << 20;

// --- Encoding: each returns a whole message (length prefix included). ---

std::string EncodeMessage(int cmd, std::string_view payload);
std::string EncodeGetVersion();
std::string EncodeSimulationStep(double target_s);  // 0: one step
std::string EncodeClose();
// Get variable: ubyte variable, string object id, then `param` as is (a typed
// value, e.g. EncodeTypedDouble for the leader's look-ahead).
std::string EncodeGetVariable(int cmd, int variable, std::string_view id,
                              std::string_view param = {});
// Set variable: ubyte variable, string object id, typed double or int.
std::string EncodeSetDouble(int cmd, int variable, std::string_view id, double value);
std::string EncodeSetInt(int cmd, int variable, std::string_view id, int value);
// changeLane: compound of a byte lane index and a double duration (s).
std::string EncodeChangeLane(std::string_view id, int lane, double duration_s);
// A typed double (type byte 0x0B, then the double), as a get parameter.
std::string EncodeTypedDouble(double value);

// --- Decoding a reply. ---

// From the first 4 bytes of a reply: how many bytes follow them.
Result<std::size_t> DecodeMessageLength(std::string_view first4);
// `body` is the reply after its length prefix. Checks the status command
// that starts every reply (echoing `cmd`) and returns the bytes after it.
Result<std::string_view> DecodeStatus(int cmd, std::string_view body);
// The response to a get command (after the status): checks its id, variable
// and object id and returns the typed value's bytes (type byte first).
Result<std::string_view> DecodeGetValue(std::string_view after_status, int response, int variable,
                                        std::string_view id);
// The version command's response (after the status).
Result<Version> DecodeVersion(std::string_view after_status);

// --- Decoding a typed value (type byte first), as DecodeGetValue returns it. ---

Result<double> DecodeDouble(std::string_view value);
Result<int> DecodeInt(std::string_view value);
Result<std::string> DecodeString(std::string_view value);
Result<std::vector<std::string>> DecodeStringList(std::string_view value);
Result<Position2D> DecodePosition(std::string_view value);
// The leader compound (string id, double gap); nullopt when SUMO sends an
// empty id, i.e. no vehicle ahead within the look-ahead.
Result<std::optional<Leader>> DecodeLeader(std::string_view value);

}  // namespace traci
}  // namespace scadas::sim
