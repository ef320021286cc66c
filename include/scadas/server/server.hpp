// Server: the driver's browser page and its HTTP + WebSocket API (`scadas serve`).
//
// One agent drives one vehicle; every browser client sees the same state.
// All agent, vehicle and memory access runs on one engine thread: network
// threads post tasks to it and get their answer posted back, so turns are
// serialised (the agent is not thread-safe) and one proposal is pending at a
// time. The HTTP library (Boost.Beast) is hidden behind the pimpl.
//
// A turn is a turn of that one conversation, whichever page sent it: the
// pages are several views of one car with one driver (a phone and the
// dashboard), not separate sessions. So a "yes" from any page answers the
// proposal that is pending, whoever asked. Every turn is broadcast to every
// page; the sender finds its own reply by the "id" it sent (and "client").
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
//   push-to-talk: {"type":"audio_start","id"?}, then binary messages of
//   16 kHz mono 16-bit little-endian PCM, then {"type":"audio_end","id"?}:
//   the server recognises it and runs the transcript as the driver's turn
//   ("heard" first, then the "turn" every page gets). A connection dropped
//   before audio_end runs nothing: the audio was only in its buffer.
// server -> client: {"type":"hello"|"state", ...state}, {"type":"telemetry", ...},
//   {"type":"turn","trace":TurnTrace,"pending","id","client","server_ms"},
//   hello, state and turn carry "conversation", an id new with each server
//   run (turn numbers restart at 1 with it);
//   {"type":"error","error":{"message","type"},"id"?}, {"type":"pong"};
//   {"type":"listening","id"} (audio_start taken), {"type":"heard","text",
//   "confidence","model","audio_s","tail_ms","id","client"};
//   with on-board speech, {"type":"speech","text","turn","id","client","bytes"}
//   for each reply sentence, followed by its audio as a binary WAV;
//   binary messages are JPEG camera frames or those WAVs ("RIFF" first).
// Every error, HTTP or WebSocket, is {"error":{"message","type"}} (HTTP with
// the matching status); bad input never ends the session.
#pragma once

#include <cstddef>
#include <functional>
#include <memory>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "scadas/agent/agent.hpp"
#include "scadas/core/speech_recognizer.hpp"
#include "scadas/core/status.hpp"
#include "scadas/core/vehicle.hpp"
#include "scadas/speech/speech_synthesizer.hpp"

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
  // Engine queue: one WebSocket page may have this many messages waiting
  // (turns, state; more get "busy"), so a page that floods waits behind
  // itself and cannot lock the others out; all clients together at most
  // max_queued_tasks (503 "busy" above). 50 pages each waiting for a reply
  // must all fit (server_load_test).
  int max_queued_per_client = 4;
  int max_queued_tasks = 1024;
  double telemetry_period_s = 0.2;  // telemetry pushed this often (when it changed)
  double frame_period_s = 0.25;     // camera checked this often (new frames only)
  int history_turns = 50;           // turns a newly connected page is shown
  double max_audio_s = 30;          // push-to-talk: longer recordings are refused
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
  // Push-to-talk audio is heard by this (borrowed; null: audio is refused).
  SpeechRecognizer* recognizer = nullptr;
  // Speech out on board (--speech onboard): each reply sentence as a WAV for
  // the pages to play (borrowed; null: the browser speaks, --speech browser).
  SpeechSynthesizer* synthesizer = nullptr;
  Voice voice;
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

// `scadas serve bench` and server_load_test: `clients` WebSocket pages on
// 127.0.0.1:port (loopback only, by design), each sending one utterance at a
// time (the next when the reply came) until `seconds` passed or it sent
// `max_turns_per_client`. As all pages share one conversation (above), a
// reply counts only when it is the one to that page's own message: its id,
// its client number and its words in the trace.
struct ServerLoadOptions {
  int port = 0;
  std::string token;  // sent as ?token= when set
  int clients = 50;
  double seconds = 30;
  long max_turns_per_client = 1'000'000;
  double reply_timeout_s = 10;  // no reply by then: dropped (and that page stops)
  // Cycled through, starting at a different one per page; empty: a mix of
  // recommendation requests, questions, "yes" and "no".
  std::vector<std::string> utterances;
};
struct ServerLoadResult {
  int clients = 0;     // pages that connected and got their "hello"
  long turns = 0;      // replies matched to their own message
  long errors = 0;     // failed connections, error replies, someone else's reply, lost connections
  long dropped = 0;    // messages with no reply within reply_timeout_s
  double seconds = 0;  // from the first message sent to the last reply
  double turns_per_s = 0;
  double p50_ms = 0, p99_ms = 0, max_ms = 0;    // send -> own reply, at the page
  double server_p50_ms = 0, server_p99_ms = 0;  // the agent's own time for the turn
  std::vector<std::string> first_errors;        // up to 10, with the page that saw them
};
// kInvalidArgument for bad options; a run with errors is still ok() (the
// counts say what went wrong).
Result<ServerLoadResult> RunServerLoad(const ServerLoadOptions& options);
nlohmann::json ToJson(const ServerLoadResult& r);

}  // namespace scadas
