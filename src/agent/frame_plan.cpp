// The plan after one frame (see frame_plan.hpp).
#include "scadas/agent/frame_plan.hpp"

#include "scadas/core/speed_policy.hpp"

namespace scadas {

Telemetry TypicalPlanTelemetry() {
  Telemetry t;
  t.speed_mph = 45;
  t.speed_limit_mph = 45;
  return t;
}

bool IsDryAndClear(const SceneFacts& plan, const Telemetry& t) {
  const SpeedRecommendation r = RecommendSpeed(plan, t);
  if (r.wet) return false;
  return !r.sight_limit_mph || *r.sight_limit_mph >= r.posted_limit_mph;
}

FramePlan PlanAfterOneFrame(const SceneAnalysis& a, const Telemetry& t,
                            const BeliefParams& params) {
  SceneBelief belief(params);
  belief.Observe(FrameEvidence::From(a, t.time_s, t.edge));
  const SceneFacts plan = belief.WorstPlausible(t);
  FramePlan p;
  p.weather = plan.weather;
  p.visibility_m = plan.visibility_m;
  p.speed_mph = RecommendSpeed(plan, t).speed_mph;
  p.dry_and_clear = IsDryAndClear(plan, t);
  return p;
}

FramePlanner OneFramePlanner() {
  return [](const SceneAnalysis& a) { return PlanAfterOneFrame(a); };
}

}  // namespace scadas
