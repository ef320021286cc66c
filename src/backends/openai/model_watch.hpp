// ModelWatch: the openai backend's ModelHealth. It holds the turn deadline
// (when each module's call must have answered), counts bad turns, sets the
// model aside after `set_aside_after` of them in a row, and while it is set
// aside probes it in the background until it answers well again.
//
// Private to scadas_backend_openai.
#pragma once

#include <chrono>
#include <condition_variable>
#include <functional>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <string_view>
#include <thread>

#include "scadas/core/model_health.hpp"

namespace scadas::llm {

struct ModelWatchOptions {
  double deadline_s = 2.0;  // 0: no deadline
  int set_aside_after = 3;  // bad turns in a row
  double reprobe_every_s = 5;
};

// Made with std::make_shared: the prober thread holds the watch while it
// runs, and ends when the probe says there is nothing left to probe.
class ModelWatch final : public ModelHealth, public std::enable_shared_from_this<ModelWatch> {
 public:
  using Time = std::chrono::steady_clock::time_point;
  // `probe`: one request like a turn's, run on the prober thread; true when
  // the model answered well and in time, false (with why) when not, nullopt
  // when there is no model left to probe (the backend is gone).
  using Probe = std::function<std::optional<bool>(std::string* why)>;
  explicit ModelWatch(ModelWatchOptions o) : o_(o) {}
  ~ModelWatch() override;
  void SetProbe(Probe p) { probe_ = std::move(p); }

  void BeginTurn() override;
  void EndTurn() override;
  ModelHealthReport Report() const override;

  // When `module`'s model call must have answered: the responder's first
  // sentence by the deadline (less a margin for the local answer), the
  // modules before it earlier, so the responder has its share. max() outside
  // a turn or with no deadline: the call is made inline, as before.
  Time AnswerBy(std::string_view module) const;
  // How long a reply that has started may take to finish.
  Time TailBy() const;
  double deadline_s() const { return o_.deadline_s; }
  bool set_aside() const;
  // A model call this turn came back good, or bad (failed, too slow, refused).
  void Good();
  void Bad(const std::string& why);
  void SetContext(int tokens, const std::string& source);

 private:
  void SetAsideLocked();
  void ProbeLoop();

  ModelWatchOptions o_;
  Probe probe_;
  mutable std::mutex mu_;
  std::condition_variable cv_;
  bool in_turn_ = false;
  Time turn_start_{};
  bool turn_bad_ = false, turn_good_ = false;
  ModelHealthReport r_;
  bool taken_back_ = false;  // by the prober, told at the next turn
  bool stopping_ = false;
  std::thread prober_;
};

}  // namespace scadas::llm
