// The local backend's actuator: decisions and direct requests to function calls.
#include <algorithm>
#include <cmath>

#include "scadas/backends/local/local_modules.hpp"
#include "scadas/core/actuator.hpp"
#include "scadas/core/adas_functions.hpp"
#include "scadas/core/units.hpp"

namespace scadas {
namespace {

// The speed the driver asked for, whole in the unit they said it in: "60"
// from a metric driver is 60 km/h exactly on the wire, not 37 mph (59.5 km/h).
FunctionCall SetSpeed(double mph, const Slots& s) {
  Units said = s.unit == "km/h" ? Units::kMetric : Units::kImperial;
  return SetSpeedCall(RoundToWhole(mph, said));
}
FunctionCall SetGap(int gap) {
  return {std::string(ToString(AdasFunction::kSetFollowingDistance)), {{"gap", gap}}};
}
FunctionCall SetLaneKeeping(bool on) {
  return {std::string(ToString(AdasFunction::kSetLaneKeeping)), {{"enabled", on}}};
}

class LocalActuator final : public Actuator {
 public:
  Result<ActuatorDecision> Decide(const RefinedQuery& q, const PendingProposal* pending,
                                  const Telemetry& t) override {
    ActuatorDecision d;
    const Slots& s = q.metadata.slots;
    switch (q.metadata.intent) {
      case Intent::kConfirm:
        if (pending)
          d.execute = pending->call;
        else
          d.refusal = "there is nothing waiting for confirmation";
        break;
      case Intent::kModify:
        if (!pending) {
          d.refusal = "there is nothing waiting for confirmation to change";
        } else if (pending->call.Is(AdasFunction::kSetSpeed) && s.speed) {
          d.execute = SetSpeed(*s.speed, s);
        } else if (pending->call.Is(AdasFunction::kSetFollowingDistance) && s.gap) {
          d.execute = SetGap(*s.gap);
        } else {
          d.refusal = "I didn't get the new value";
        }
        break;
      case Intent::kSetSpeed:
        if (s.speed)
          d.propose = SetSpeed(*s.speed, s);
        else
          d.refusal = "I didn't get the speed you want";
        break;
      case Intent::kAdjustSpeed: {
        double base = t.set_speed_mph.value_or(t.speed_mph);
        double target = std::max(0.0, base + s.delta.value_or(0));
        d.propose = SetSpeed(target, s);
        break;
      }
      case Intent::kSetFollowingDistance: {
        if (s.gap) {
          d.propose = SetGap(*s.gap);
          break;
        }
        int target = std::clamp(t.gap + s.gap_delta.value_or(0), 1, 4);
        if (target == t.gap) {
          d.refusal = t.gap == 4 ? "the following distance is already at its farthest setting"
                                 : "the following distance is already at its closest setting";
        } else {
          d.propose = SetGap(target);
        }
        break;
      }
      case Intent::kCallFunction: {
        Result<FunctionCall> call = CallFromSlots(s);
        if (call.ok())
          d.propose = *call;
        else
          d.refusal = "I didn't get what you want changed";
        break;
      }
      case Intent::kSetLaneKeeping:
        if (!s.enabled) {
          d.refusal = "I didn't get whether you want lane keeping on or off";
        } else if (*s.enabled == t.lane_keeping) {
          d.refusal = std::string("lane keeping is already ") + (t.lane_keeping ? "on" : "off");
        } else {
          d.propose = SetLaneKeeping(*s.enabled);
        }
        break;
      default:
        break;
    }
    return d;
  }
};

}  // namespace

std::unique_ptr<Actuator> MakeLocalActuator() { return std::make_unique<LocalActuator>(); }

}  // namespace scadas
