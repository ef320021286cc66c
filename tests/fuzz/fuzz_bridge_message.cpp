// Fuzz target: the simulator link's decoders (bridge_messages.hpp) on
// arbitrary bytes: PUB multipart messages (parts split at NUL bytes here),
// command requests as the bridge reads them and acknowledgements as the
// vehicle reads them. Nothing throws; a request the guard accepts is in bounds.
#include <cstdint>
#include <cstdlib>
#include <string>
#include <string_view>
#include <vector>

#include "scadas/core/bridge_messages.hpp"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using namespace scadas;
  std::string_view bytes(reinterpret_cast<const char*>(data), size);
  std::vector<std::string> parts;
  size_t start = 0;
  for (size_t i = 0; i <= bytes.size(); ++i) {
    if (i == bytes.size() || bytes[i] == '\0') {
      parts.emplace_back(bytes.substr(start, i - start));
      start = i + 1;
    }
  }
  Result<BridgeMessage> m = DecodeBridgeMessage(parts);
  if (m.ok()) {
    if (!m->header.is_object()) std::abort();
    if (m->kind == BridgeMessage::Kind::kTelemetry) {
      Result<Telemetry> t = DecodeTelemetry(m->header);
      if (t.ok() && !t->valid) std::abort();
    }
  }
  nlohmann::json id;
  Result<FunctionCall> call = DecodeCommandRequest(bytes, &id);
  if (call.ok()) {
    Telemetry t;
    t.speed_limit_mph = 45;
    if (ValidateFunctionCall(*call, t).ok() && call->name == "set_speed" &&
        call->arguments.at("speed").get<double>() > MaxAllowedSpeedMph(t)) {
      std::abort();
    }
  }
  (void)id.dump();
  Result<CommandAck> ack = DecodeCommandAck(bytes, 1);
  if (ack.ok() && !ack->ok && ack->error.empty()) std::abort();
  return 0;
}
