// Clock: the one seam for time. Everything that measures a duration, ages a
// message or waits for a deadline asks a Clock, so a test can hand in a
// TestClock and move time itself instead of sleeping.
//
// Both readings are in seconds as doubles. MonoSeconds() is monotonic with an
// arbitrary origin (use it for ages, timeouts and durations); WallSeconds()
// is the Unix time (use it only to compare with stored calendar times).
// Implementations are thread-safe.
#pragma once

#include <atomic>

namespace scadas {

class Clock {
 public:
  virtual ~Clock() = default;
  virtual double MonoSeconds() const = 0;
  virtual double WallSeconds() const = 0;

  // The process's real clock (CLOCK_MONOTONIC and the system clock); lives
  // for the whole program, so options may point at it by default.
  static const Clock& Real();
};

// A clock that stands still until the test moves it. Both readings move
// together; the wall reading starts at `wall_start_s`.
class TestClock final : public Clock {
 public:
  explicit TestClock(double mono_start_s = 0, double wall_start_s = 1767254400 /* 2026-01-01 */)
      : mono_s_(mono_start_s), wall_offset_s_(wall_start_s - mono_start_s) {}
  double MonoSeconds() const override { return mono_s_.load(); }
  double WallSeconds() const override { return mono_s_.load() + wall_offset_s_; }
  void Advance(double seconds) { mono_s_.store(mono_s_.load() + seconds); }

 private:
  std::atomic<double> mono_s_;
  const double wall_offset_s_;
};

// Milliseconds (or seconds) since it was made or last restarted, on `clock`.
class Stopwatch {
 public:
  explicit Stopwatch(const Clock& clock = Clock::Real())
      : clock_(&clock), start_s_(clock.MonoSeconds()) {}
  double seconds() const { return clock_->MonoSeconds() - start_s_; }
  double ms() const { return seconds() * 1000; }
  void Restart() { start_s_ = clock_->MonoSeconds(); }

 private:
  const Clock* clock_;
  double start_s_;
};

}  // namespace scadas
