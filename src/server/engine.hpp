// The server's engine: one thread that owns every agent, vehicle and memory
// call. Network code posts tasks; results go out through the Broadcast hook.
// Private to src/server.
#pragma once

#include <chrono>
#include <condition_variable>
#include <deque>
#include <functional>
#include <memory>
#include <mutex>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <thread>

#include "scadas/memory/scene_memory.hpp"
#include "scadas/server/server.hpp"

namespace scadas::server {

// A message for every connected page: text (JSON) or binary (JPEG).
using Broadcast = std::function<void(std::shared_ptr<const std::string> data, bool binary)>;

class Engine {
 public:
  Engine(DriveSession session, const ServerOptions& options, Broadcast broadcast);
  ~Engine();  // Stop()
  Engine(const Engine&) = delete;
  Engine& operator=(const Engine&) = delete;

  void Start();
  void Stop();
  // Queues a task for the engine thread; false when the queue is full or the
  // engine stopped (the caller answers "busy"). Tasks never throw out: an
  // exception is logged and dropped.
  bool Post(std::function<void()> task);

  // --- engine thread only ---
  // Runs one turn: the driver's words in `text`, or (button pressed) Confirm
  // or Cancel of the pending proposal. kInvalidArgument for empty or too
  // long words, kFailedPrecondition for a button with nothing (or another
  // proposal than `expected_turn`'s) pending. Broadcasts the turn and fresh
  // telemetry.
  Result<nlohmann::json> Turn(ButtonPress button, const std::string& text,
                              std::optional<int> expected_turn, const nlohmann::json& request_id,
                              int client, std::optional<double> heard_confidence = std::nullopt);
  // Push-to-talk: recognises `pcm` (16 kHz mono 16-bit little-endian bytes),
  // broadcasts what was heard and runs it as a turn. kFailedPrecondition
  // when this server does not listen, kInvalidArgument when nothing was heard.
  Result<nlohmann::json> SpokenTurn(const std::string& pcm, const nlohmann::json& request_id,
                                    int client);
  nlohmann::json State(int clients) const;
  // Sets the car's signals (Vehicle::SetSignals) and answers, and
  // broadcasts, the telemetry with them; kFailedPrecondition on the
  // simulator, whose driver works them.
  Result<nlohmann::json> SetSignals(const nlohmann::json& fields);
  Result<nlohmann::json> Audit(const AuditFilter& filter);
  std::shared_ptr<const std::string> LatestFrame() const { return last_frame_; }

 private:
  void Loop();
  void Tick(bool force);
  nlohmann::json PendingJson() const;
  nlohmann::json TelemetryMessage();
  // On-board speech out: a "speech" message and the sentence's WAV.
  void Speak(const std::string& sentence, int turn, const nlohmann::json& request_id, int client);

  DriveSession s_;
  ServerOptions o_;
  Broadcast broadcast_;

  std::mutex mu_;
  std::condition_variable cv_;
  std::deque<std::function<void()>> tasks_;
  bool stopping_ = false;
  std::thread thread_;

  // Engine-thread state.
  int pending_turn_ = 0;  // the turn whose proposal is pending (0: none)
  std::deque<nlohmann::json> history_;
  nlohmann::json last_telemetry_;
  std::chrono::steady_clock::time_point last_telemetry_sent_{};
  std::chrono::steady_clock::time_point last_frame_check_{};
  std::shared_ptr<const std::string> last_frame_;
  long frames_sent_ = 0;
  int turns_ = 0;
  // Names this run's dialogue in "hello", "state" and "turn": turn numbers
  // start at 1 again after a restart, and a page that outlived the server
  // (a car's tablet across an ignition cycle) tells the two apart by it.
  const std::string conversation_;
};

}  // namespace scadas::server
