#include "engine.hpp"

#include <spdlog/spdlog.h>

#include <cstdint>
#include <cstdio>
#include <random>

#include "scadas/core/adas_functions.hpp"
#include "scadas/core/sentences.hpp"
#include "scadas/core/turn_trace.hpp"

namespace scadas::server {

namespace {

using Clock = std::chrono::steady_clock;

std::shared_ptr<const std::string> Shared(const nlohmann::json& j) {
  return std::make_shared<const std::string>(
      j.dump(-1, ' ', false, nlohmann::json::error_handler_t::replace));
}

std::string Trim(const std::string& s) {
  const char* ws = " \t\r\n";
  size_t b = s.find_first_not_of(ws);
  if (b == std::string::npos) return "";
  size_t e = s.find_last_not_of(ws);
  return s.substr(b, e - b + 1);
}

}  // namespace

namespace {
// 64 random bits in hex: unique across restarts without any state on disk.
std::string NewConversationId() {
  std::random_device rd;
  const std::uint64_t v = (static_cast<std::uint64_t>(rd()) << 32) ^ rd();
  char buf[17];
  std::snprintf(buf, sizeof buf, "%016llx", static_cast<unsigned long long>(v));
  return buf;
}
}  // namespace

Engine::Engine(DriveSession session, const ServerOptions& options, Broadcast broadcast)
    : s_(std::move(session)),
      o_(options),
      broadcast_(std::move(broadcast)),
      conversation_(NewConversationId()) {}

Engine::~Engine() { Stop(); }

void Engine::Start() {
  thread_ = std::thread([this] { Loop(); });
}

void Engine::Stop() {
  {
    std::lock_guard<std::mutex> lock(mu_);
    stopping_ = true;
  }
  cv_.notify_all();
  if (thread_.joinable()) thread_.join();
}

bool Engine::Post(std::function<void()> task) {
  {
    std::lock_guard<std::mutex> lock(mu_);
    if (stopping_ || static_cast<int>(tasks_.size()) >= o_.max_queued_tasks) return false;
    tasks_.push_back(std::move(task));
  }
  cv_.notify_one();
  return true;
}

void Engine::Loop() {
  const auto period = std::chrono::duration_cast<Clock::duration>(
      std::chrono::duration<double>(std::min(o_.telemetry_period_s, o_.frame_period_s)));
  auto next_tick = Clock::now();
  while (true) {
    std::function<void()> task;
    {
      std::unique_lock<std::mutex> lock(mu_);
      cv_.wait_until(lock, next_tick, [this] { return stopping_ || !tasks_.empty(); });
      if (stopping_) return;
      if (!tasks_.empty()) {
        task = std::move(tasks_.front());
        tasks_.pop_front();
      }
    }
    try {
      if (task) task();
      if (Clock::now() >= next_tick) {
        Tick(false);
        next_tick = Clock::now() + period;
      }
    } catch (const std::exception& e) {
      spdlog::error("server engine: a task failed: {}", e.what());
    } catch (...) {
      spdlog::error("server engine: a task failed");
    }
  }
}

nlohmann::json Engine::PendingJson() const {
  const PendingProposal* p = s_.agent->pending();
  if (p == nullptr) return nullptr;
  // The question the page shows, in the table's words and the driver's units.
  const Units units = s_.info.value("units", "") == "metric" ? Units::kMetric : Units::kImperial;
  return {{"name", p->call.name},
          {"arguments", p->call.arguments},
          {"turn", pending_turn_},
          {"reason", p->reason},
          {"question", PageQuestion(p->call, units)}};
}

nlohmann::json Engine::TelemetryMessage() {
  nlohmann::json m = {{"type", "telemetry"}};
  Result<Telemetry> t = s_.vehicle->ReadTelemetry();
  if (t.ok()) {
    m["telemetry"] = *t;
    m["valid"] = t->valid;
  } else {
    m["telemetry"] = nullptr;
    m["valid"] = false;
    m["error"] = {{"message", t.status().message()}, {"type", "unavailable_error"}};
  }
  m["pending"] = PendingJson();
  return m;
}

void Engine::Tick(bool force) {
  const auto now = Clock::now();
  nlohmann::json m = TelemetryMessage();
  // Unchanged telemetry goes out once a second, so a page can tell the link is alive.
  if (force || m != last_telemetry_ || now - last_telemetry_sent_ > std::chrono::seconds(1)) {
    last_telemetry_ = m;
    last_telemetry_sent_ = now;
    broadcast_(Shared(m), false);
  }
  if (now - last_frame_check_ >= std::chrono::duration<double>(o_.frame_period_s) || force) {
    last_frame_check_ = now;
    std::optional<std::string> frame = s_.vehicle->LatestFrameJpeg();
    if (frame && !frame->empty() && (!last_frame_ || *last_frame_ != *frame)) {
      last_frame_ = std::make_shared<const std::string>(std::move(*frame));
      ++frames_sent_;
      broadcast_(last_frame_, true);
    }
  }
}

Result<nlohmann::json> Engine::SpokenTurn(const std::string& bytes,
                                          const nlohmann::json& request_id, int client) {
  if (s_.recognizer == nullptr)
    return Status::FailedPrecondition("this server does not listen (no speech recogniser)");
  const Pcm pcm = PcmFromLe16(bytes);
  Result<Transcript> heard = s_.recognizer->Recognize(pcm);
  if (!heard.ok()) return heard.status();
  broadcast_(Shared({{"type", "heard"},
                     {"text", heard->text},
                     {"confidence", heard->confidence},
                     {"model", heard->model},
                     {"audio_s", heard->audio_s},
                     {"tail_ms", heard->tail_ms},
                     {"id", request_id},
                     {"client", client}}),
             false);
  if (heard->text.empty()) {
    char s[16];
    std::snprintf(s, sizeof s, "%.1f", pcm.seconds());
    return Status::InvalidArgument(std::string("no words were heard in the ") + s +
                                   " s recording; hold the button while you speak");
  }
  return Turn(ButtonPress::kNone, heard->text, std::nullopt, request_id, client, heard->confidence);
}

Result<nlohmann::json> Engine::Turn(ButtonPress button, const std::string& text,
                                    std::optional<int> expected_turn,
                                    const nlohmann::json& request_id, int client,
                                    std::optional<double> heard_confidence) {
  std::string utterance;
  if (button == ButtonPress::kNone) {
    utterance = Trim(text);
    if (utterance.empty()) return Status::InvalidArgument("the utterance is empty");
    if (utterance.size() > o_.max_utterance_chars) {
      return Status::InvalidArgument("the utterance is longer than " +
                                     std::to_string(o_.max_utterance_chars) + " characters");
    }
  } else {
    if (s_.agent->pending() == nullptr) {
      return Status::FailedPrecondition(
          std::string("nothing is waiting for ") +
          (button == ButtonPress::kConfirm ? "confirmation" : "cancelling"));
    }
    if (expected_turn && *expected_turn != pending_turn_) {
      return Status::FailedPrecondition("that proposal is no longer pending (the one from turn " +
                                        std::to_string(pending_turn_) + " is)");
    }
  }
  TurnInput in;
  if (s_.make_input) {
    in = s_.make_input(utterance);
  } else {
    in.utterance = utterance;
  }
  in.button = button;  // typed: the agent takes it as the decision, not as words
  in.heard_confidence = heard_confidence;
  // Each sentence of the reply as soon as the agent passes it on (streamed
  // and cleared by the guard): the page shows and speaks it before the turn
  // ends. The "turn" message below still carries the whole reply.
  bool streamed = false;  // sentences went out (and were spoken) while the reply streamed
  in.on_sentence = [this, &request_id, client, &streamed](const std::string& sentence) {
    streamed = true;
    broadcast_(Shared({{"type", "sentence"},
                       {"text", sentence},
                       {"turn", turns_ + 1},
                       {"id", request_id},
                       {"client", client}}),
               false);
    Speak(sentence, turns_ + 1, request_id, client);
  };
  const auto start = Clock::now();
  TurnTrace trace = s_.agent->RunTurn(in);
  const double ms = std::chrono::duration<double, std::milli>(Clock::now() - start).count();
  ++turns_;
  if (s_.agent->pending() == nullptr) {
    pending_turn_ = 0;
  } else if (trace.proposal) {
    pending_turn_ = trace.turn;
  }
  nlohmann::json j = trace;
  history_.push_back(j);
  while (static_cast<int>(history_.size()) > o_.history_turns) history_.pop_front();
  nlohmann::json m = {{"type", "turn"},
                      {"conversation", conversation_},
                      {"trace", j},
                      {"pending", PendingJson()},
                      {"id", request_id},
                      {"client", client},
                      {"server_ms", ms},
                      {"input", button == ButtonPress::kConfirm  ? "confirm"
                                : button == ButtonPress::kCancel ? "cancel"
                                : heard_confidence               ? "audio"
                                                                 : "utterance"}};
  broadcast_(Shared(m), false);
  // A reply that did not stream (the local backend) is spoken whole, after
  // the turn's text is on the pages.
  if (!streamed) {
    for (const std::string& s : SplitSentences(trace.response))
      Speak(s, trace.turn, request_id, client);
  }
  Tick(true);  // the command's effect, at once
  return j;
}

nlohmann::json Engine::State(int clients) const {
  nlohmann::json j = {{"type", "state"},       {"conversation", conversation_},
                      {"info", s_.info},       {"turns", turns_},
                      {"clients", clients},    {"memory", s_.memory != nullptr},
                      {"frames", frames_sent_}};
  Result<Telemetry> t = s_.vehicle->ReadTelemetry();
  j["telemetry"] = t.ok() ? nlohmann::json(*t) : nlohmann::json();
  j["valid"] = t.ok() && t->valid;
  if (!t.ok()) j["telemetry_error"] = t.status().message();
  j["pending"] = PendingJson();
  j["speech"] = {{"listens", s_.recognizer != nullptr},
                 {"speaks", s_.synthesizer != nullptr ? "onboard" : "browser"}};
  j["history"] = nlohmann::json::array();
  for (const auto& h : history_) j["history"].push_back(h);
  return j;
}

Result<nlohmann::json> Engine::SetSignals(const nlohmann::json& fields) {
  if (Status s = s_.vehicle->SetSignals(fields); !s.ok()) return s;
  Tick(true);  // every page sees the new signals at once
  return TelemetryMessage();
}

void Engine::Speak(const std::string& sentence, int turn, const nlohmann::json& request_id,
                   int client) {
  if (s_.synthesizer == nullptr) return;
  Result<Pcm> pcm = s_.synthesizer->Synthesize(sentence, s_.voice);
  if (!pcm.ok()) {
    spdlog::warn("serve: no speech for a sentence: {}", pcm.status().message());
    return;
  }
  auto wav = std::make_shared<const std::string>(EncodeWav(*pcm));
  broadcast_(Shared({{"type", "speech"},
                     {"text", sentence},
                     {"turn", turn},
                     {"id", request_id},
                     {"client", client},
                     {"bytes", wav->size()}}),
             false);
  broadcast_(wav, true);  // right behind its "speech" message, in order
}

Result<nlohmann::json> Engine::Audit(const AuditFilter& filter) {
  if (s_.memory == nullptr)
    return Status::Unavailable("the scene memory is off (started with --no-memory)");
  Result<std::vector<AuditEntry>> rows = s_.memory->Audit(filter);
  if (!rows.ok()) return rows.status();
  nlohmann::json entries = nlohmann::json::array();
  for (const AuditEntry& e : *rows) entries.push_back(e);
  return nlohmann::json{{"entries", entries}, {"count", entries.size()}};
}

}  // namespace scadas::server
