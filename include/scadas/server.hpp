// Server: the driver's browser page and its HTTP + WebSocket API (`scadas serve`).
//
// One agent drives one vehicle; every browser client sees the same state.
// All agent, vehicle and memory access runs on one engine thread: network
// threads post tasks to it and get their answer posted back, so turns are
// serialised (the agent is not thread-safe) and one proposal is pending at a
// time. The HTTP library (Boost.Beast) is hidden behind the pimpl.
//
// HTTP:  GET /            the page (embedded at build time: web/)
//        GET /api/state   telemetry, pending proposal, recent turns
//        POST /api/turn   {"utterance"} -> TurnTrace JSON (DESIGN.md)
//        POST /api/confirm, POST /api/cancel  {"turn"?} -> TurnTrace JSON
//        GET /api/memory/audit?weather=&road=&since=&decided=&limit=
//        GET /api/frame.jpg the newest camera frame
//        GET /ws          WebSocket upgrade
// WebSocket, client -> server (text, JSON):
//   {"type":"utterance","text":"...","id"?}  {"type":"confirm","turn"?,"id"?}
//   {"type":"cancel","id"?}  {"type":"state"}  {"type":"ping"}
// server -> client: {"type":"hello"|"state", ...state}, {"type":"telemetry", ...},
//   {"type":"turn","trace":TurnTrace,"pending","id","client","server_ms"},
//   {"type":"error","error":{"message","type"},"id"?}, {"type":"pong"};
//   binary messages are JPEG camera frames.
// Every error, HTTP or WebSocket, is {"error":{"message","type"}} (HTTP with
// the matching status); bad input never ends the session.
#pragma once

#include <cstddef>
#include <functional>
#include <memory>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "scadas/agent.hpp"
#include "scadas/status.hpp"
#include "scadas/vehicle.hpp"

namespace scadas {

class SceneMemory;

struct ServerOptions {
  std::string host = "127.0.0.1";
  int port = 8080;  // 0: any free port (see Server::port())
  // When set, /api/* and /ws need "Authorization: Bearer <token>" or
  // "?token=<token>". Binding a non-loopback host without one is refused.
  std::string token;
  // Origins (e.g. "http://tablet.local:8080") a WebSocket or POST may come
  // from besides the server's own; requests without Origin (scripts) pass.
  std::vector<std::string> allowed_origins;
  std::size_t max_body_bytes = 64 * 1024;        // HTTP request body: 413 above
  std::size_t max_message_bytes = 64 * 1024;     // WebSocket: error reply above
  std::size_t hard_message_bytes = 1024 * 1024;  // WebSocket: connection closed (1009) above
  std::size_t max_utterance_chars = 1000;
  int max_queued_tasks = 32;        // engine queue; 503 "busy" above
  double telemetry_period_s = 0.2;  // telemetry pushed this often (when it changed)
  double frame_period_s = 0.25;     // camera checked this often (new frames only)
  int history_turns = 50;           // turns a newly connected page is shown
};

// What the server drives. Everything here is used on the engine thread only.
struct DriveSession {
  Agent* agent = nullptr;         // borrowed, must outlive the server
  Vehicle* vehicle = nullptr;     // the agent's vehicle (telemetry, frames)
  SceneMemory* memory = nullptr;  // may be null: audit answers 503
  // Builds a turn's input from the words (e.g. adds the scene facts the
  // simulator's renderer drew); null: the utterance alone.
  std::function<TurnInput(const std::string& utterance)> make_input;
  nlohmann::json info = nlohmann::json::object();  // shown in the state ("mode", "scenario")
};

class Server {
 public:
  // Binds, starts the network and engine threads and returns. kInvalidArgument
  // for bad options (no agent, non-loopback host without a token), kIOError
  // when the address cannot be bound.
  static Result<std::unique_ptr<Server>> Start(DriveSession session, ServerOptions options);
  ~Server();  // Stop() and join
  Server(const Server&) = delete;
  Server& operator=(const Server&) = delete;

  int port() const;         // the bound port (useful with port 0)
  std::string url() const;  // "http://host:port/"
  // Blocks until Stop() (from another thread or a signal handler thread).
  void Wait();
  // Thread-safe; idempotent.
  void Stop();

 private:
  struct Impl;
  explicit Server(std::unique_ptr<Impl> impl);
  std::unique_ptr<Impl> impl_;
};

}  // namespace scadas
