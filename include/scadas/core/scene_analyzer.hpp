// SceneAnalyzer: a camera frame in, SceneFacts and a fixed-wording description out.
#pragma once

#include <memory>
#include <nlohmann/json_fwd.hpp>
#include <string>
#include <vector>

#include "scadas/core/module_usage.hpp"
#include "scadas/core/road_conditions.hpp"
#include "scadas/core/scene.hpp"
#include "scadas/core/status.hpp"

namespace scadas {

// How likely each weather is in one frame, one number a row of the
// road-conditions table (by WeatherIndex); they sum to 1. The scene belief
// (over time) fuses these, frame by frame, instead of trusting one call.
struct WeatherProbabilities {
  std::vector<double> p = std::vector<double>(WeatherCount(), 1.0 / WeatherCount());  // flat

  double Of(Weather w) const {
    const int i = WeatherIndex(w);
    return i < 0 ? 0 : p[i];
  }
  // For an analyser that gives only a call and a confidence: the call gets
  // the confidence, the others share the rest. An unknown call is flat.
  static WeatherProbabilities FromCall(Weather call, double confidence) {
    WeatherProbabilities w;
    const int k = WeatherIndex(call);
    if (k < 0) return w;
    const int n = WeatherCount();
    const double c = confidence < 1.0 / n ? 1.0 / n : (confidence > 1 ? 1.0 : confidence);
    for (int i = 0; i < n; ++i) w.p[i] = i == k ? c : (1 - c) / (n - 1);
    return w;
  }
};
// {"clear": p, "rain": p, ...}: the table's words.
void to_json(nlohmann::json& j, const WeatherProbabilities& w);

struct SceneAnalysis {
  SceneFacts facts;
  double confidence = 0;           // 0..1: how sure the analyser is of the weather call
  WeatherProbabilities weather_p;  // per-frame probabilities behind the call
  // The picture is unlike what the analyser knows: its call is not to be
  // trusted (facts.weather is then kUnknown and weather_p near flat).
  bool unsure = false;
  std::string description;  // Describe(facts) for the local analyser
  ModuleUsage usage;
};

class SceneAnalyzer {
 public:
  virtual ~SceneAnalyzer() = default;
  // `image` holds encoded bytes (JPEG/PNG). Undecodable input is
  // kInvalidArgument; the analyser never crashes on odd images.
  virtual Result<SceneAnalysis> Analyze(const std::string& image) = 0;

  // A model's reading that came after the turn had answered on board: too
  // late to be spoken, still evidence for the belief of the turns after.
  // `image` is the frame it read, to find its time and place.
  struct LateReading {
    std::string image;
    SceneAnalysis analysis;
  };
  // The late readings since the last call (none for an analyser that answers in time).
  virtual std::vector<LateReading> TakeLateReadings() { return {}; }
};

}  // namespace scadas
