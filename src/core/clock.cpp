#include "scadas/core/clock.hpp"

#include <time.h>

namespace scadas {
namespace {

double Read(clockid_t id) {
  timespec ts{};
  clock_gettime(id, &ts);
  return static_cast<double>(ts.tv_sec) + static_cast<double>(ts.tv_nsec) * 1e-9;
}

class RealClock final : public Clock {
 public:
  double MonoSeconds() const override { return Read(CLOCK_MONOTONIC); }
  double WallSeconds() const override { return Read(CLOCK_REALTIME); }
};

}  // namespace

const Clock& Clock::Real() {
  static const RealClock clock;
  return clock;
}

}  // namespace scadas
