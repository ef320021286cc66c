#include "operations.hpp"

#include <climits>
#include <cstdint>
#include <optional>

#include "scadas/memory/audit_query.hpp"

namespace scadas::server {
namespace {

// A message's "turn" (which proposal a confirm or cancel means). Only a whole
// number within int is one: narrowing 4294967298 would wrap it onto turn 2
// and confirm a proposal the client did not name. Absent or null: none.
bool ReadTurnNumber(const nlohmann::json& m, std::optional<int>* out) {
  if (!m.contains("turn") || m["turn"].is_null()) return true;
  const nlohmann::json& v = m["turn"];
  if (v.is_number_unsigned()) {
    if (v.get<std::uint64_t>() > static_cast<std::uint64_t>(INT_MAX)) return false;
    *out = static_cast<int>(v.get<std::uint64_t>());
    return true;
  }
  if (!v.is_number_integer()) return false;
  const std::int64_t n = v.get<std::int64_t>();
  if (n < INT_MIN || n > INT_MAX) return false;
  *out = static_cast<int>(n);
  return true;
}

// A field given as a string (every query parameter is one); nullopt when absent.
std::optional<std::string> TextField(const nlohmann::json& fields, const char* key) {
  if (!fields.contains(key) || !fields[key].is_string()) return std::nullopt;
  return fields[key].get<std::string>();
}

// utterance, confirm and cancel: one turn of the agent. Words for an
// utterance; a pressed button, and optionally which proposal it answers,
// for confirm and cancel.
ReadInput ReadTurn(ButtonPress button) {
  return [button](const OperationInput& in) -> Result<Work> {
    std::string words;
    std::optional<int> expected;
    if (button == ButtonPress::kNone) {
      // The page's message says "text", the HTTP body "utterance" (docs/server.md).
      const bool http = in.via == Transport::kHttp;
      const char* field = http ? "utterance" : "text";
      std::optional<std::string> text = TextField(in.fields, field);
      if (!text) {
        return Status::InvalidArgument(std::string(http ? "the body" : "an utterance") +
                                       " needs a string \"" + field + "\"");
      }
      words = std::move(*text);
    } else if (!ReadTurnNumber(in.fields, &expected)) {
      return Status::InvalidArgument("\"turn\" must be a turn number");
    }
    return Work([button, words, expected, id = in.id,
                 client = in.client](const EngineContext& c) -> Result<Answer> {
      Result<nlohmann::json> trace = c.engine.Turn(button, words, expected, id, client);
      if (!trace.ok()) return trace.status();
      return JsonAnswer(*trace);
    });
  };
}

// audio_end: the recording the page streamed, heard and run as a turn.
Result<Work> ReadSpoken(const OperationInput& in) {
  if (in.audio.empty())
    return Status::InvalidArgument("no audio came between audio_start and audio_end");
  return Work(
      [audio = in.audio, id = in.id, client = in.client](const EngineContext& c) -> Result<Answer> {
        Result<nlohmann::json> trace = c.engine.SpokenTurn(audio, id, client);
        if (!trace.ok()) return trace.status();
        return JsonAnswer(*trace);
      });
}

Result<Work> ReadAudit(const OperationInput& in) {
  AuditQueryText q;
  q.weather = TextField(in.fields, "weather");
  q.road = TextField(in.fields, "road");
  q.since = TextField(in.fields, "since");
  q.decided = TextField(in.fields, "decided");
  q.limit = TextField(in.fields, "limit");
  Result<AuditFilter> parsed = ParseAuditQuery(q, "");
  if (!parsed.ok()) return parsed.status();
  const AuditFilter f = *parsed;
  return Work([f](const EngineContext& c) -> Result<Answer> {
    Result<nlohmann::json> entries = c.engine.Audit(f);
    if (!entries.ok()) return entries.status();
    return JsonAnswer(*entries);
  });
}

// The car's own signals set by hand (the virtual car): {"wipers", "wipers_auto",
// "headlights", "fog_lights", "outside_temp_c"}, any of them; checked here,
// so bad values are a 400 before the engine sees them.
Result<Work> ReadSignals(const OperationInput& in) {
  CarSignals probe;
  if (Status s = CarSignalsFromJson(in.fields, &probe); !s.ok()) return s;
  return Work([fields = in.fields](const EngineContext& c) -> Result<Answer> {
    Result<nlohmann::json> t = c.engine.SetSignals(fields);
    if (!t.ok()) return t.status();
    return JsonAnswer(*t);
  });
}

// For an operation that takes no input.
ReadInput Always(Work work) {
  return [work = std::move(work)](const OperationInput&) -> Result<Work> { return work; };
}

Result<Answer> State(const EngineContext& c) { return JsonAnswer(c.engine.State(c.clients)); }

Result<Answer> Frame(const EngineContext& c) {
  std::shared_ptr<const std::string> frame = c.engine.LatestFrame();
  if (!frame) return Status::NotFound("no camera frame yet (the virtual vehicle has no camera)");
  return Answer{"image/jpeg", *frame};
}

Result<Work> ReadPing(const OperationInput& in) {
  return Work([id = in.id](const EngineContext&) -> Result<Answer> {
    return JsonAnswer({{"type", "pong"}, {"id", id}});
  });
}

// A turn's success is the "turn" message every page gets: no answer of its own.
Operation TurnOperation(const char* ws_type, const char* http_path, ButtonPress button) {
  return {ws_type, "POST", http_path, ReadTurn(button), /*on_engine=*/true, /*ws_answers=*/false};
}

std::vector<Operation> MakeOperations() {
  return {
      TurnOperation("utterance", "/api/turn", ButtonPress::kNone),
      TurnOperation("confirm", "/api/confirm", ButtonPress::kConfirm),
      TurnOperation("cancel", "/api/cancel", ButtonPress::kCancel),
      {"audio_end", nullptr, nullptr, ReadSpoken, /*on_engine=*/true, /*ws_answers=*/false},
      {"state", "GET", "/api/state", Always(State)},
      {"signals", "POST", "/api/signals", ReadSignals, /*on_engine=*/true},
      {"ping", nullptr, nullptr, ReadPing, /*on_engine=*/false},
      {nullptr, "GET", "/api/memory/audit", ReadAudit},
      {nullptr, "GET", "/api/frame.jpg", Always(Frame)},
  };
}

}  // namespace

Answer JsonAnswer(const nlohmann::json& j) {
  return {"application/json", j.dump(-1, ' ', false, nlohmann::json::error_handler_t::replace)};
}

const std::vector<Operation>& Operations() {
  static const std::vector<Operation> ops = MakeOperations();
  return ops;
}

std::string WebSocketTypesInWords() {
  std::vector<std::string> types;
  for (const Operation& op : Operations()) {
    if (op.ws_type != nullptr) types.push_back(op.ws_type);
  }
  std::string words;
  for (size_t i = 0; i < types.size(); ++i) {
    if (i > 0) words += i + 1 == types.size() ? " or " : ", ";
    words += types[i];
  }
  return words;
}

}  // namespace scadas::server
