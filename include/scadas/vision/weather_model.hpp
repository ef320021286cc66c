// The weather classifier of the local scene analyser: a multinomial logistic
// regression over image signals (SceneSignals), temperature-scaled so that its
// probabilities are calibrated, with a novelty test that makes it say
// "unsure" on pictures unlike the ones it was fitted on.
//
// The model is plain data (JSON, data/vision/weather_model.json, compiled into
// the binary); `scadas vision train` fits it. Pure functions, no OpenCV here.
#pragma once

#include <array>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "scadas/core/scene_analyzer.hpp"
#include "scadas/core/status.hpp"
#include "scadas/vision/local_scene_analyzer.hpp"

namespace scadas::vision {

// Class order of every per-class array: clear, rain, fog.
inline constexpr int kWeatherClasses = 3;
Weather WeatherOfClass(int k);
int ClassOfWeather(Weather w);  // -1 for kUnknown

// The model's inputs, in a fixed order; names in WeatherFeatureNames().
std::vector<double> WeatherFeatures(const SceneSignals& s);
const std::vector<std::string>& WeatherFeatureNames();

struct WeatherModel {
  std::vector<std::string> features;  // must equal WeatherFeatureNames()
  std::vector<double> mean, scale;    // standardisation: z = (x - mean) / scale
  // Logits: bias[k] + sum_j weights[k][j] * z_j, divided by temperature.
  std::array<double, kWeatherClasses> bias{};
  std::array<std::vector<double>, kWeatherClasses> weights;
  double temperature = 1;
  // Novelty: per-class diagonal Gaussians over z; a frame's novelty is its
  // smallest mean squared standardised distance to a class. Above
  // soft_novelty the probabilities flatten gradually; above max_novelty the
  // frame is "unsure".
  std::array<std::vector<double>, kWeatherClasses> class_mean, class_scale;
  double soft_novelty = 4, max_novelty = 12;
  nlohmann::json provenance;  // how it was trained (command, splits, figures)

  static Result<WeatherModel> FromJson(const nlohmann::json& j);
  nlohmann::json ToJson() const;
};

// The model compiled into the binary (data/vision/weather_model.json).
const WeatherModel& DefaultWeatherModel();

struct WeatherCall {
  WeatherProbabilities p;
  Weather weather = Weather::kUnknown;
  double confidence = 0;  // p of the call; when unsure, how little any call is worth
  double novelty = 0;
  bool unsure = false;
};

// Probabilities before novelty and frame-quality handling (for training).
std::array<double, kWeatherClasses> RawProbabilities(const WeatherModel& m,
                                                     const std::vector<double>& x,
                                                     double temperature);
double Novelty(const WeatherModel& m, const std::vector<double>& x);

// The calibrated call for one frame. Featureless, truncated or novel frames
// are unsure: weather kUnknown, probabilities near flat, low confidence.
WeatherCall ClassifyWeather(const WeatherModel& m, const SceneSignals& s, bool featureless);

// One training example: the signals of a frame and its true weather.
struct WeatherSample {
  std::vector<double> x;
  int label = 0;
  double weight = 1;
  std::string source;  // e.g. "rendered:train", "real:tune"
};

struct TrainOptions {
  double l2 = 0.002;    // ridge penalty on the (standardised) weights
  int iterations = 6000;
  double learning_rate = 0.5;
};

// Fits the logistic weights on `train`, the temperature on `calibration`
// (grid search on the weighted log loss), and the novelty bounds on `train`.
Result<WeatherModel> TrainWeatherModel(const std::vector<WeatherSample>& train,
                                       const std::vector<WeatherSample>& calibration,
                                       const TrainOptions& options = {});

}  // namespace scadas::vision
