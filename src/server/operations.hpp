// The API's operations, each declared once: its WebSocket message type, its
// HTTP route, how its input is read and checked, and what it does on the
// engine thread. hub.cpp dispatches both transports through this one
// table, so an input is read, and refused, the same way on either.
// Private to src/server.
#pragma once

#include <functional>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "engine.hpp"
#include "scadas/core/status.hpp"

namespace scadas::server {

enum class Transport { kHttp, kWebSocket };

// One request or message, whichever way it came.
struct OperationInput {
  Transport via = Transport::kHttp;
  // HTTP: the JSON body of a POST (an empty body is {}), or the query
  // parameters of a GET (each a string). WebSocket: the message itself.
  nlohmann::json fields = nlohmann::json::object();
  nlohmann::json id;  // the caller's "id", echoed in what the turn sends; null: none
  int client = 0;     // the page that sent it (WebSocket); 0 over HTTP
  // audio_end: the PCM the page streamed since its audio_start (WsSession).
  std::string audio;
};

// A successful operation's answer: the HTTP body, or the WebSocket message
// back to the sender.
struct Answer {
  std::string content_type = "application/json";
  std::string body;
};
Answer JsonAnswer(const nlohmann::json& j);

// What an operation runs with once its input has been read.
struct EngineContext {
  Engine& engine;
  int clients;  // pages connected now
};
// An operation with its input read. Errors are a Status, which the transport
// turns into its one error shape (HTTP status and type, or an "error" message).
using Work = std::function<Result<Answer>(const EngineContext&)>;
// Reads and checks an input (kInvalidArgument when it is bad). Called on the
// network thread: it must not touch the engine.
using ReadInput = std::function<Result<Work>(const OperationInput&)>;

struct Operation {
  const char* ws_type;      // the WebSocket message "type"; nullptr: not on the WebSocket
  const char* http_method;  // nullptr: not over HTTP
  const char* http_path;
  ReadInput read;
  // False: the work needs no engine and runs at once on the network thread
  // (ping), where it must not touch ctx.engine.
  bool on_engine = true;
  // False: on a WebSocket a success sends nothing back, as the engine
  // broadcasts it to every page already (a turn).
  bool ws_answers = true;
};

// Every operation, in the order the WebSocket types are listed in errors.
const std::vector<Operation>& Operations();

// "utterance, confirm, cancel, state or ping": the WebSocket types, for the
// error that names an unknown one.
std::string WebSocketTypesInWords();

}  // namespace scadas::server
