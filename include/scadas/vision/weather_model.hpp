// The weather classifier of the local scene analyser: a multinomial logistic
// regression over image signals (SceneSignals), temperature-scaled so that its
// probabilities are calibrated, with a novelty test that makes it say
// "unsure" on pictures unlike the ones it was fitted on.
//
// The model is plain data (JSON, data/vision/weather_model.json, compiled into
// the binary); `scadas vision train` fits it. Pure functions, no OpenCV here.
#pragma once

#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "scadas/core/scene_analyzer.hpp"
#include "scadas/core/status.hpp"
#include "scadas/vision/local_scene_analyzer.hpp"

namespace scadas::vision {

// Class k of the model is the road-conditions table's weather of index k
// (WeatherAt, WeatherIndex): one class a row, in the table's order.
Weather WeatherOfClass(int k);
int ClassOfWeather(Weather w);  // -1 for kUnknown

// The model's inputs, in a fixed order; names in WeatherFeatureNames().
std::vector<double> WeatherFeatures(const SceneSignals& s);
const std::vector<std::string>& WeatherFeatureNames();

struct WeatherModel {
  std::vector<std::string> features;  // must equal WeatherFeatureNames()
  std::vector<double> mean, scale;    // standardisation: z = (x - mean) / scale
  // Logits: bias[k] + sum_j weights[k][j] * z_j, divided by temperature.
  // One entry a class (a table row); the model file names each class's
  // weather, and one trained without a row of the table does not load.
  std::vector<double> bias;
  std::vector<std::vector<double>> weights;
  double temperature = 1;
  // Novelty: per-class diagonal Gaussians over z; a frame's novelty is its
  // smallest mean squared standardised distance to a class. Above
  // soft_novelty the probabilities flatten gradually; above max_novelty the
  // frame is "unsure".
  std::vector<std::vector<double>> class_mean, class_scale;
  double soft_novelty = 4, max_novelty = 12;
  nlohmann::json provenance;  // how it was trained (command, splits, figures)

  // `partial`: a model of fewer weathers than the table (the one to keep
  // when a weather is added); a missing class has no weights.
  static Result<WeatherModel> FromJson(const nlohmann::json& j, bool partial = false);
  nlohmann::json ToJson() const;
};

// The model compiled into the binary (data/vision/weather_model.json).
const WeatherModel& DefaultWeatherModel();

// What a camera must show before its "clear" may mean a dry road in open
// air. Rain and fog both put a veil of scattered white light before the
// scene: it washes the colours out and hides the blue of the sky. A frame
// with neither colour nor blue sky cannot tell a dry overcast road from a
// wet one, whatever the classifier learned, so it may not prefer clear over
// rain by more than this evidence allows; and fog, which would veil the
// distance and the sky, is unlikely where both show (issue 25).
//
// And snow on the road shows as white ground in front of the car
// (SceneSignals::white_ground): without it a white-cover weather (snow) is
// held to the little the evidence allows.
struct ClearAirEvidence {
  double dry = 0;          // 0..1: colour or blue sky (sun-lit, unveiled)
  double open_air = 0;     // 0..1: blue sky and a horizon that keeps its contrast
  double white_cover = 0;  // 0..1: white, colourless ground before the car
};

// Where each cue starts and stops counting (ramps from lo to hi). Chosen on
// physics with margins on both real folders and the rendered matrix
// (docs/vision.md, "Clear-air evidence"); one place, read by everything.
struct ClearAirParams {
  double blue_lo = 0.03, blue_hi = 0.08;          // blue_sky share above the horizon
  double colour_lo = 0.15, colour_hi = 0.22;      // mean saturation (balanced)
  double contrast_lo = 0.25, contrast_hi = 0.45;  // far_contrast at the horizon
  double fog_cut = 0.9;                   // share of fog's probability open air takes away at most
  double white_lo = 0.1, white_hi = 0.3;  // white_ground share of the nearest ground
  double white_floor = 0.1;  // share of a white-cover weather kept with no white ground
};

ClearAirEvidence MeasureClearAir(const SceneSignals& s, const ClearAirParams& params = {});
// The classifier's probabilities held to the evidence: clear at most
// 1 / (1 - dry) times as likely as rain (no bound at dry = 1), fog cut by
// open air, snow cut without white cover. Mass taken from clear goes to
// rain, from fog to clear, from snow to the rest in proportion.
WeatherProbabilities HoldToClearAir(const WeatherProbabilities& p, const ClearAirEvidence& e,
                                    const ClearAirParams& params = {});
// The snow part alone (also applied to unsure frames by day): a white-cover
// weather keeps max(white_floor, white_cover) of its probability, the rest
// going to the others in proportion.
WeatherProbabilities HoldToWhiteCover(const WeatherProbabilities& p, const ClearAirEvidence& e,
                                      const ClearAirParams& params = {});

struct WeatherCall {
  WeatherProbabilities p;
  Weather weather = Weather::kUnknown;
  double confidence = 0;  // p of the call; when unsure, how little any call is worth
  double novelty = 0;
  bool unsure = false;
  ClearAirEvidence clear_air;  // not applied at night; to unsure frames only the white cover
};

// Probabilities before novelty and frame-quality handling (for training).
std::vector<double> RawProbabilities(const WeatherModel& m, const std::vector<double>& x,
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
  double l2 = 0.002;  // ridge penalty on the (standardised) weights
  int iterations = 6000;
  double learning_rate = 0.5;
  // A model to keep: its classes, standardisation, temperature and novelty
  // bounds stay exactly as they are and only the table's weathers it lacks
  // are fitted, so adding a weather changes nothing the others answered.
  const WeatherModel* keep = nullptr;
};

// Fits the logistic weights on `train`, the temperature on `calibration`
// (grid search on the weighted log loss), and the novelty bounds on `train`.
Result<WeatherModel> TrainWeatherModel(const std::vector<WeatherSample>& train,
                                       const std::vector<WeatherSample>& calibration,
                                       const TrainOptions& options = {});

}  // namespace scadas::vision
