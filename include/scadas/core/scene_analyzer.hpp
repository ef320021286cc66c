// SceneAnalyzer: a camera frame in, SceneFacts and a fixed-wording description out.
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "scadas/core/module_usage.hpp"
#include "scadas/core/scene.hpp"
#include "scadas/core/status.hpp"

namespace scadas {

// How likely each weather is in one frame; the three sum to 1. The scene
// belief (over time) fuses these, frame by frame, instead of trusting one call.
struct WeatherProbabilities {
  double clear = 1.0 / 3, rain = 1.0 / 3, fog = 1.0 / 3;

  double Of(Weather w) const {
    switch (w) {
      case Weather::kClear:
        return clear;
      case Weather::kRain:
        return rain;
      case Weather::kFog:
        return fog;
      default:
        return 0;
    }
  }
  // For an analyser that gives only a call and a confidence: the call gets
  // the confidence, the other two share the rest. An unknown call is flat.
  static WeatherProbabilities FromCall(Weather call, double confidence) {
    WeatherProbabilities p;
    if (call == Weather::kUnknown) return p;
    const double c = confidence < 1.0 / 3 ? 1.0 / 3 : (confidence > 1 ? 1.0 : confidence);
    const double rest = (1 - c) / 2;
    p.clear = call == Weather::kClear ? c : rest;
    p.rain = call == Weather::kRain ? c : rest;
    p.fog = call == Weather::kFog ? c : rest;
    return p;
  }
};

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
