// Fuzz target: the TraCI codec's decoders (sim/traci_codec.hpp) on arbitrary
// bytes taken as a reply from SUMO: the 4-byte length prefix, then the body
// as the client reads it (status, get response, typed value), and every typed
// value decoder on the body directly. Nothing throws or reads past the input;
// what decodes fits in the bytes it came from.
#include <cstdint>
#include <cstdlib>
#include <string>
#include <string_view>
#include <vector>

#include "traci_codec.hpp"
#include "traci_constants.hpp"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using namespace scadas;
  using namespace scadas::sim::traci;
  std::string_view bytes(reinterpret_cast<const char*>(data), size);
  Result<std::size_t> length = DecodeMessageLength(bytes.substr(0, 4));
  if (length.ok() && *length > kMaxMessageBytes - 4) std::abort();
  std::string_view body = bytes.substr(bytes.size() < 4 ? bytes.size() : 4);

  // As the client reads a get: status for the command, then the response.
  Result<std::string_view> after = DecodeStatus(kCmdGetVehicleVariable, body);
  if (after.ok()) {
    if (after->size() > body.size()) std::abort();
    Result<std::string_view> value =
        DecodeGetValue(*after, kResponseGetVehicleVariable, kSpeed, "ego");
    if (value.ok()) (void)DecodeDouble(*value);
    (void)DecodeVersion(*after);
  }

  (void)DecodeDouble(body);
  (void)DecodeInt(body);
  (void)DecodePosition(body);
  (void)DecodeLeader(body);
  Result<std::string> s = DecodeString(body);
  if (s.ok() && s->size() > body.size()) std::abort();
  Result<std::vector<std::string>> ids = DecodeStringList(body);
  if (ids.ok()) {
    std::size_t total = 0;
    for (const std::string& id : *ids) total += 4 + id.size();
    if (total > body.size()) std::abort();
  }
  return 0;
}
