// The turn deadline and the model's standing (see model_watch.hpp).
#include "model_watch.hpp"

#include <spdlog/spdlog.h>

namespace scadas::llm {
namespace {

// The share of the deadline the modules before the responder may use: the
// responder's first sentence (at the paper's pace 0.8 s after it is asked)
// needs the rest.
constexpr double kBeforeResponderShare = 0.6;
// Room kept at the end for the local answer and passing it on.
constexpr double kMarginShare = 0.05;
// A reply that has started may take this many deadlines to finish.
constexpr double kTailDeadlines = 5;

std::chrono::steady_clock::duration Secs(double s) {
  return std::chrono::duration_cast<std::chrono::steady_clock::duration>(
      std::chrono::duration<double>(s));
}

}  // namespace

ModelWatch::~ModelWatch() {
  {
    std::lock_guard<std::mutex> lock(mu_);
    stopping_ = true;
  }
  cv_.notify_all();
  // The prober holds a reference while it runs: this runs on it, or after it.
  if (prober_.joinable() && prober_.get_id() == std::this_thread::get_id()) {
    prober_.detach();
  } else if (prober_.joinable()) {
    prober_.join();
  }
}

void ModelWatch::BeginTurn() {
  std::lock_guard<std::mutex> lock(mu_);
  in_turn_ = true;
  turn_start_ = std::chrono::steady_clock::now();
  turn_bad_ = turn_good_ = false;
  r_.set_aside_this_turn = false;
  r_.taken_back_this_turn = taken_back_;
  taken_back_ = false;
}

void ModelWatch::EndTurn() {
  std::lock_guard<std::mutex> lock(mu_);
  in_turn_ = false;
  if (turn_bad_) {
    ++r_.bad_turns_in_a_row;
  } else if (turn_good_) {
    r_.bad_turns_in_a_row = 0;
  }
}

ModelHealthReport ModelWatch::Report() const {
  std::lock_guard<std::mutex> lock(mu_);
  ModelHealthReport r = r_;
  r.deadline_s = o_.deadline_s;
  // During a turn, one that is already bad counts.
  if (in_turn_ && turn_bad_) ++r.bad_turns_in_a_row;
  return r;
}

ModelWatch::Time ModelWatch::AnswerBy(std::string_view module) const {
  std::lock_guard<std::mutex> lock(mu_);
  if (!in_turn_ || o_.deadline_s <= 0) return Time::max();
  const double share = module == "responder" ? 1.0 - kMarginShare : kBeforeResponderShare;
  return turn_start_ + Secs(o_.deadline_s * share);
}

ModelWatch::Time ModelWatch::TailBy() const {
  std::lock_guard<std::mutex> lock(mu_);
  if (!in_turn_ || o_.deadline_s <= 0) return Time::max();
  return turn_start_ + Secs(o_.deadline_s * kTailDeadlines);
}

bool ModelWatch::set_aside() const {
  std::lock_guard<std::mutex> lock(mu_);
  return r_.standing == ModelStanding::kSetAside;
}

void ModelWatch::Good() {
  std::lock_guard<std::mutex> lock(mu_);
  turn_good_ = true;
}

void ModelWatch::Bad(const std::string& why) {
  std::lock_guard<std::mutex> lock(mu_);
  if (!turn_bad_ && r_.standing == ModelStanding::kInUse &&
      r_.bad_turns_in_a_row + 1 >= o_.set_aside_after) {
    SetAsideLocked();
  }
  turn_bad_ = true;
  r_.last_trouble = why;
}

void ModelWatch::SetContext(int tokens, const std::string& source) {
  std::lock_guard<std::mutex> lock(mu_);
  r_.context_tokens = tokens;
  r_.context_source = source;
}

void ModelWatch::SetAsideLocked() {
  spdlog::warn("the model is set aside after {} bad turns in a row; probing it every {} s",
               o_.set_aside_after, o_.reprobe_every_s);
  r_.standing = ModelStanding::kSetAside;
  r_.set_aside_this_turn = true;
  r_.probes = 0;
  if (prober_.joinable()) prober_.join();  // a prober that took it back has ended
  if (probe_) prober_ = std::thread([self = shared_from_this()] { self->ProbeLoop(); });
}

void ModelWatch::ProbeLoop() {
  std::unique_lock<std::mutex> lock(mu_);
  while (!stopping_ && r_.standing == ModelStanding::kSetAside) {
    if (cv_.wait_for(lock, Secs(o_.reprobe_every_s), [this] { return stopping_; })) return;
    lock.unlock();
    std::string why;
    const std::optional<bool> well = probe_(&why);
    lock.lock();
    if (!well) return;
    ++r_.probes;
    if (*well) {
      spdlog::warn("the model answered a probe well: taken back");
      r_.standing = ModelStanding::kInUse;
      r_.bad_turns_in_a_row = 0;
      r_.last_trouble.clear();
      taken_back_ = true;
    } else {
      r_.last_trouble = why;
    }
  }
}

}  // namespace scadas::llm
