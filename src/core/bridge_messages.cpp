#include "scadas/core/bridge_messages.hpp"

namespace scadas {

namespace {

nlohmann::json ParseObject(std::string_view text) {
  nlohmann::json j = nlohmann::json::parse(text.begin(), text.end(), nullptr,
                                           /*allow_exceptions=*/false);
  if (j.is_discarded() || !j.is_object()) return nlohmann::json();
  return j;
}

}  // namespace

Result<BridgeMessage> DecodeBridgeMessage(const std::vector<std::string>& parts) {
  if (parts.empty()) return Status::InvalidArgument("empty message from the bridge");
  BridgeMessage m;
  const std::string& topic = parts[0];
  if (topic == "telemetry") {
    if (parts.size() != 2)
      return Status::InvalidArgument("telemetry message without one JSON part");
    m.kind = BridgeMessage::Kind::kTelemetry;
  } else if (topic == "frame") {
    if (parts.size() != 3) {
      return Status::InvalidArgument("frame message without a header and an image part");
    }
    m.kind = BridgeMessage::Kind::kFrame;
    m.jpeg = parts[2];
  } else {
    return Status::InvalidArgument("unknown topic from the bridge");
  }
  m.header = ParseObject(parts[1]);
  if (m.header.is_null()) return Status::InvalidArgument(topic + " part is not a JSON object");
  return m;
}

Result<Telemetry> DecodeTelemetry(const nlohmann::json& message) {
  if (!message.is_object()) return Status::InvalidArgument("telemetry is not a JSON object");
  auto valid = message.find("valid");
  if (valid == message.end() || !valid->is_boolean() || !valid->get<bool>()) {
    auto error = message.find("error");
    if (error != message.end() && error->is_string() && !error->get<std::string>().empty()) {
      return Status::Unavailable(error->get<std::string>());
    }
    return Status::Unavailable("the simulator marked its state invalid");
  }
  Telemetry t;
  if (Status s = TelemetryFromJson(message, &t); !s.ok()) {
    return Status::InvalidArgument("bad telemetry from the bridge: " + s.message());
  }
  return t;
}

Result<FunctionCall> DecodeCommandRequest(std::string_view body, nlohmann::json* id) {
  nlohmann::json req = ParseObject(body);
  if (id != nullptr) *id = nullptr;
  if (req.is_null()) return Status::InvalidArgument("the request is not a JSON object");
  if (auto it = req.find("id"); it != req.end() && id != nullptr) *id = *it;
  return FunctionCallFromJson(req);
}

Result<CommandAck> DecodeCommandAck(std::string_view body, long expected_id) {
  nlohmann::json rep = ParseObject(body);
  if (rep.is_null()) return Status::InvalidArgument("the acknowledgement is not a JSON object");
  auto id = rep.find("id");
  if (id == rep.end() || !id->is_number_integer() || id->get<long long>() != expected_id) {
    return Status::InvalidArgument("the acknowledgement answers another command");
  }
  auto ok = rep.find("ok");
  if (ok == rep.end() || !ok->is_boolean()) {
    return Status::InvalidArgument("the acknowledgement has no boolean 'ok'");
  }
  CommandAck a;
  a.ok = ok->get<bool>();
  if (auto applied = rep.find("applied"); applied != rep.end()) a.applied = *applied;
  if (auto t = rep.find("sim_time_s"); t != rep.end() && t->is_number())
    a.sim_time_s = t->get<double>();
  if (!a.ok) {
    auto error = rep.find("error");
    a.error = error != rep.end() && error->is_string() && !error->get<std::string>().empty()
                  ? error->get<std::string>()
                  : "the simulator refused the command";
  }
  return a;
}

}  // namespace scadas
