// What the speed policy plans after one frame alone: a fresh scene belief fed
// that frame (FrameEvidence::From), then its WorstPlausible reading. `scadas
// vision eval` scores photos by it (vision/vision_eval.hpp: the dangerous
// misses, a wet or foggy road planned as dry and clear), and the planner
// lives here because the belief is above the vision module.
#pragma once

#include "scadas/agent/scene_belief.hpp"
#include "scadas/core/scene.hpp"
#include "scadas/core/scene_analyzer.hpp"
#include "scadas/vision/vision_eval.hpp"

namespace scadas {

// The car the plan is made for: driving at a 45 mph limit (a typical road
// between town and highway), no ACC set, no map anchor and none of the car's
// own signals (the camera alone).
Telemetry TypicalPlanTelemetry();

// A plan is dry and clear when the policy plans a dry road (clear, or an
// unknown weather it does not treat as wet) and the visibility, if any, does
// not lower the speed below the posted limit.
bool IsDryAndClear(const SceneFacts& plan, const Telemetry& t);

FramePlan PlanAfterOneFrame(const SceneAnalysis& a, const Telemetry& t = TypicalPlanTelemetry(),
                            const BeliefParams& params = {});

// PlanAfterOneFrame at TypicalPlanTelemetry, as vision eval takes it.
FramePlanner OneFramePlanner();
// How OneFramePlanner plans, in words for a report.
inline constexpr const char* kOneFramePlanNote =
    "a fresh scene belief fed the frame alone, its worst plausible reading at a 45 mph limit";

}  // namespace scadas
