#include "scene_classification.hpp"

#include <algorithm>
#include <cmath>

#include "scadas/core/road_conditions.hpp"
#include "scadas/vision/weather_model.hpp"

namespace scadas::vision {
namespace {

// Visibility for the weather call, as its row models it: the fit when the
// weather veils the view (fog); in a slippery weather that does not (rain)
// the fit is the lower bound of a long range the camera cannot resolve, and
// on a dry road more so.
double VisibilityM(Weather weather, const FrameSignals& fs) {
  const double vis_fit = FittedVisibilityM(fs.scene);
  const WeatherRow* w = FindWeather(weather);
  if (!w) return std::round(std::clamp(vis_fit, 10.0, 1000.0));  // unsure: no dry day's floor
  // Without a usable ground profile, a typical fog value.
  if (w->veils_view)
    return std::round(std::clamp(fs.haze_rows >= 6 ? vis_fit : 80.0, 10.0, 1000.0));
  if (w->Slippery()) return std::round(std::clamp(vis_fit, 150.0, 1000.0));
  return std::round(std::clamp(vis_fit, 1000.0, 5000.0));
}

Traffic TrafficOf(int vehicles) {
  return vehicles <= 1 ? Traffic::kLight : vehicles <= 4 ? Traffic::kModerate : Traffic::kHeavy;
}

}  // namespace

double FittedVisibilityM(const SceneSignals& s) {
  return s.haze_beta > 1e-4 ? 3.912 / s.haze_beta : 1e5;
}

RoadType ClassifyRoad(const SceneSignals& s) {
  return s.urban_score > 0 ? RoadType::kUrban : RoadType::kHighway;
}

Light ClassifyLight(const SceneSignals& s) {
  return s.mean_luma < 50 || (s.top_luma < 66 && s.mean_luma < 80) ? Light::kNight : Light::kDay;
}

SceneClassification ClassifyScene(const FrameSignals& fs) {
  SceneFacts f;
  f.light = ClassifyLight(fs.scene);
  SceneSignals model_input = fs.scene;
  model_input.night = f.light == Light::kNight;
  const bool featureless = fs.scene.featureless;
  const WeatherCall call = ClassifyWeather(DefaultWeatherModel(), model_input, featureless);
  f.weather = call.weather;
  if (!featureless) {
    f.road_type = ClassifyRoad(fs.scene);
    f.visibility_m = VisibilityM(f.weather, fs);
    if (f.light == Light::kNight) f.visibility_m = std::min(*f.visibility_m, 100.0);
    f.lane_markings = fs.scene.marking_lines > 0;
    f.lanes = std::max(1, fs.lanes);
    f.vehicles_ahead = fs.vehicles;
    f.traffic = TrafficOf(fs.vehicles);
    f.pedestrians = fs.pedestrians;
  }
  SceneClassification out;
  out.analysis.facts = f;
  out.analysis.confidence = std::round(call.confidence * 100) / 100;
  out.analysis.weather_p = call.p;
  out.analysis.unsure = call.unsure;
  out.analysis.description = Describe(f);
  out.weather_novelty = call.novelty;
  out.dry_evidence = call.clear_air.dry;
  out.open_air = call.clear_air.open_air;
  return out;
}

}  // namespace scadas::vision
