// Scene classification: the signals of one frame in, SceneAnalysis out
// (private to scadas_vision). Pure functions of plain numbers: no image, no
// OpenCV, so the decisions can be pinned on hand-written signals. The signals
// come from ExtractFrameSignals (frame_signals.hpp).
#pragma once

#include "frame_signals.hpp"
#include "scadas/core/scene.hpp"
#include "scadas/core/scene_analyzer.hpp"

namespace scadas::vision {

// Visibility the haze fit implies (Koschmieder: 3.912 / beta), in metres;
// 1e5 when the fit found no extinction.
double FittedVisibilityM(const SceneSignals& s);

// Urban when the sides above the horizon are structure rather than sky or
// green (s.urban_score > 0), else highway.
RoadType ClassifyRoad(const SceneSignals& s);

// Night: a dark frame, or a dark top of the frame (night sky, unlit facades)
// even when lit windows and headlights brighten the rest.
Light ClassifyLight(const SceneSignals& s);

struct SceneClassification {
  SceneAnalysis analysis;                 // facts, confidence, weather_p, unsure, description
  double weather_novelty = 0;             // how unlike the model's training frames (SceneSignals)
  double dry_evidence = 0, open_air = 0;  // what held the call (ClearAirEvidence)
};

// The whole call for one frame: light, weather (the calibrated model of
// weather_model.hpp, fed `signals.scene` with the light call as its `night`),
// and, unless the frame is featureless, road type, visibility, lanes,
// traffic and pedestrians. A featureless frame leaves those unknown.
SceneClassification ClassifyScene(const FrameSignals& signals);

}  // namespace scadas::vision
