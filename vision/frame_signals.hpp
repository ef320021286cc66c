// Signal extraction: one camera frame in, plain numbers out (private to
// scadas_vision). Everything that looks at pixels is here or in the helpers
// it calls (haze_fit, lane_markings, road_users); what the numbers mean for
// the scene is decided in scene_classification.hpp, which sees no image.
#pragma once

#include <string>

#include "scadas/core/status.hpp"
#include "scadas/vision/local_scene_analyzer.hpp"

namespace scadas::vision {

// What the classification reads about one frame: the measurements that
// `scadas vision describe --signals` shows, plus the few only the decisions need.
struct FrameSignals {
  // night and weather_novelty stay unset: they are the classification's.
  SceneSignals scene;
  int haze_rows = 0;  // ground rows behind scene.haze_beta; 0: no usable ground profile
  // Counted only on frames with features (scene.featureless false):
  int vehicles = 0;
  int lanes = 0;        // lanes in our direction between the markings; 0: no marking found
  int pedestrians = 0;  // 0 unless options.detect_pedestrians and the road is urban
};

// Decodes `image` (encoded bytes: JPEG, PNG, BMP, ...) and measures it.
// Undecodable, truncated beyond decoding, tiny (< kMinSide) or oddly shaped
// input is kInvalidArgument with a message naming the problem.
Result<FrameSignals> ExtractFrameSignals(const std::string& image,
                                         const LocalSceneAnalyzerOptions& options);

}  // namespace scadas::vision
