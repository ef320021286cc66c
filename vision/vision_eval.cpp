// Scoring an analyser on labelled frames (scadas/vision_eval.hpp): the
// accuracy tables and the weather calibration. Reading the frames and their
// labels is in labelled_frames.cpp.
#include "scadas/vision/vision_eval.hpp"

#include <algorithm>
#include <cmath>
#include <set>
#include <sstream>

#include "scadas/core/file_bytes.hpp"

namespace scadas {
namespace {

std::string Pct(int num, int den) {
  if (den == 0) return "n/a";
  std::ostringstream o;
  o.setf(std::ios::fixed);
  o.precision(1);
  o << 100.0 * num / den << " % (" << num << "/" << den << ")";
  return o.str();
}

}  // namespace

void Confusion::Add(std::string_view truth, std::string_view answer) {
  ++cells[std::string(truth)][std::string(answer)];
  ++total;
  if (truth == answer) ++correct;
}

std::string Confusion::Markdown(const std::vector<std::string>& order) const {
  std::vector<std::string> labels = order;
  auto add = [&labels](const std::string& l) {
    if (std::find(labels.begin(), labels.end(), l) == labels.end()) labels.push_back(l);
  };
  std::set<std::string> used;
  for (const auto& [t, row] : cells) {
    used.insert(t);
    for (const auto& [a, n] : row) used.insert(a);
  }
  for (const std::string& l : used) add(l);
  labels.erase(std::remove_if(labels.begin(), labels.end(),
                              [&used](const std::string& l) { return !used.count(l); }),
               labels.end());
  std::ostringstream o;
  o << "| truth \\ answer |";
  for (const std::string& l : labels) o << " " << l << " |";
  o << "\n|---|";
  for (size_t i = 0; i < labels.size(); ++i) o << "---:|";
  o << "\n";
  for (const std::string& t : labels) {
    auto it = cells.find(t);
    if (it == cells.end()) continue;
    o << "| " << t << " |";
    for (const std::string& a : labels) {
      auto c = it->second.find(a);
      o << " " << (c == it->second.end() ? 0 : c->second) << " |";
    }
    o << "\n";
  }
  return o.str();
}

namespace {

// Accumulates (probabilities, truth) pairs into a WeatherCalibration.
class CalibrationCounter {
 public:
  void Add(const SceneAnalysis& a, Weather truth) {
    const double p[3] = {a.weather_p.clear, a.weather_p.rain, a.weather_p.fog};
    const Weather w[3] = {Weather::kClear, Weather::kRain, Weather::kFog};
    int top = 0;
    for (int k = 1; k < 3; ++k) {
      if (p[k] > p[top]) top = k;
    }
    const int bin = std::clamp(static_cast<int>(p[top] * kBins), 0, kBins - 1);
    ++n_[bin];
    conf_[bin] += p[top];
    if (w[top] == truth) ++hit_[bin];
    for (int k = 0; k < 3; ++k) brier_ += std::pow(p[k] - (w[k] == truth ? 1.0 : 0.0), 2);
    log_loss_ -= std::log(std::max(1e-6, a.weather_p.Of(truth)));
    if (a.facts.weather != truth && a.facts.weather != Weather::kUnknown && a.confidence >= 0.8) {
      ++out_.confident_wrong;
    }
    if (a.unsure) ++out_.unsure;
    ++out_.frames;
  }
  WeatherCalibration Finish() const {
    WeatherCalibration c = out_;
    for (int b = 0; b < kBins; ++b) {
      ReliabilityBin r;
      r.lo = static_cast<double>(b) / kBins;
      r.hi = static_cast<double>(b + 1) / kBins;
      r.frames = n_[b];
      if (n_[b] > 0) {
        r.mean_confidence = conf_[b] / n_[b];
        r.accuracy = static_cast<double>(hit_[b]) / n_[b];
        c.ece += static_cast<double>(n_[b]) / c.frames * std::abs(r.accuracy - r.mean_confidence);
      }
      c.bins.push_back(r);
    }
    if (c.frames > 0) {
      c.brier = brier_ / c.frames;
      c.log_loss = log_loss_ / c.frames;
    }
    return c;
  }

 private:
  static constexpr int kBins = 10;
  int n_[kBins] = {0}, hit_[kBins] = {0};
  double conf_[kBins] = {0};
  double brier_ = 0, log_loss_ = 0;
  WeatherCalibration out_;
};

std::string Fixed3(double v) {
  std::ostringstream o;
  o.setf(std::ios::fixed);
  o.precision(3);
  o << v;
  return o.str();
}

}  // namespace

std::string WeatherCalibration::Markdown() const {
  std::ostringstream o;
  o << "weather calibration over " << frames << " frames: ECE " << Fixed3(ece) << ", Brier "
    << Fixed3(brier) << ", log loss " << Fixed3(log_loss) << "; wrong weather at confidence >= 0.8: "
    << confident_wrong << "; unsure: " << unsure << "\n\n";
  o << "| confidence | frames | mean confidence | accuracy |\n|---|---:|---:|---:|\n";
  for (const ReliabilityBin& b : bins) {
    if (b.frames == 0) continue;
    o << "| " << Fixed3(b.lo).substr(0, 3) << "-" << Fixed3(b.hi).substr(0, 3) << " | " << b.frames
      << " | " << Fixed3(b.mean_confidence) << " | " << Fixed3(b.accuracy) << " |\n";
  }
  return o.str();
}

nlohmann::json WeatherCalibration::ToJson() const {
  nlohmann::json bs = nlohmann::json::array();
  for (const ReliabilityBin& b : bins) {
    bs.push_back({{"lo", b.lo},
                  {"hi", b.hi},
                  {"frames", b.frames},
                  {"mean_confidence", b.mean_confidence},
                  {"accuracy", b.accuracy}});
  }
  return {{"frames", frames},     {"ece", ece},
          {"brier", brier},       {"log_loss", log_loss},
          {"confident_wrong", confident_wrong}, {"unsure", unsure},
          {"bins", bs}};
}

VisionEval EvaluateFrames(const std::vector<LabelledFrame>& frames, SceneAnalyzer& analyzer,
                          bool include_flagged) {
  VisionEval ev;
  CalibrationCounter calibration;
  std::vector<double> ratios, confidences;
  for (const LabelledFrame& lf : frames) {
    if (lf.flagged && !include_flagged) continue;
    ++ev.frames;
    std::string bytes = lf.bytes;
    if (bytes.empty()) {
      Result<std::string> b = ReadFileBytes(lf.file);
      if (b.ok()) bytes = std::move(*b);
    }
    Result<SceneAnalysis> a = analyzer.Analyze(bytes);
    if (!a.ok()) {
      ++ev.errors;
      // An error counts as a wrong answer everywhere.
      if (lf.weather) ev.weather.Add(ToString(*lf.weather), "error");
      if (lf.road_type) ev.road_type.Add(ToString(*lf.road_type), "error");
      continue;
    }
    const SceneFacts& f = a->facts;
    confidences.push_back(a->confidence);
    if (lf.weather) {
      ev.weather.Add(ToString(*lf.weather), ToString(f.weather));
      ev.weather_by_group[lf.group].Add(ToString(*lf.weather), ToString(f.weather));
      if (*lf.weather != Weather::kUnknown) calibration.Add(*a, *lf.weather);
    }
    if (lf.road_type) ev.road_type.Add(ToString(*lf.road_type), ToString(f.road_type));
    if (lf.light) ev.light.Add(ToString(*lf.light), ToString(f.light));
    if (lf.traffic) ev.traffic.Add(ToString(*lf.traffic), ToString(f.traffic));
    if (lf.lanes) ev.lanes.Add(std::to_string(*lf.lanes), f.lanes ? std::to_string(*f.lanes) : "?");
    if (lf.vehicles_ahead) {
      const int err = f.vehicles_ahead.value_or(0) - *lf.vehicles_ahead;
      ++ev.vehicle_frames;
      ev.vehicles_mean_error += err;
      ev.vehicles_mean_abs_error += std::abs(err);
    }
    if (lf.weather == Weather::kFog && lf.visibility_m && *lf.visibility_m > 0) {
      ++ev.fog_frames_with_truth;
      double r = f.visibility_m ? *f.visibility_m / *lf.visibility_m : 0;
      ratios.push_back(r);
      if (r >= 1 / 1.5 && r <= 1.5) ++ev.fog_visibility_within_1_5;
    }
  }
  auto median = [](std::vector<double> v) {
    if (v.empty()) return 0.0;
    std::nth_element(v.begin(), v.begin() + v.size() / 2, v.end());
    return v[v.size() / 2];
  };
  if (ev.vehicle_frames > 0) {
    ev.vehicles_mean_error /= ev.vehicle_frames;
    ev.vehicles_mean_abs_error /= ev.vehicle_frames;
  }
  ev.fog_visibility_ratio_median = median(ratios);
  ev.median_confidence = median(confidences);
  ev.calibration = calibration.Finish();
  return ev;
}

nlohmann::json VisionEval::ToJson() const {
  auto conf = [](const Confusion& c) {
    return nlohmann::json{{"accuracy", c.Accuracy()},
                          {"correct", c.correct},
                          {"total", c.total},
                          {"confusion", c.cells}};
  };
  nlohmann::json groups = nlohmann::json::object();
  for (const auto& [g, c] : weather_by_group) groups[g] = conf(c);
  return {{"frames", frames},
          {"errors", errors},
          {"weather", conf(weather)},
          {"road_type", conf(road_type)},
          {"light", conf(light)},
          {"traffic", conf(traffic)},
          {"lanes", conf(lanes)},
          {"vehicles_ahead",
           {{"frames", vehicle_frames},
            {"mean_abs_error", vehicles_mean_abs_error},
            {"mean_error", vehicles_mean_error}}},
          {"weather_by_group", groups},
          {"fog_visibility",
           {{"frames", fog_frames_with_truth},
            {"within_1_5", fog_visibility_within_1_5},
            {"median_ratio", fog_visibility_ratio_median}}},
          {"median_confidence", median_confidence},
          {"calibration", calibration.ToJson()}};
}

std::string VisionEval::Markdown() const {
  std::ostringstream o;
  o << "frames: " << frames << ", analyser errors: " << errors << "\n\n";
  o << "weather accuracy: " << Pct(weather.correct, weather.total) << "\n\n";
  o << weather.Markdown({"clear", "rain", "fog", "unknown", "error"}) << "\n";
  if (calibration.frames > 0) o << calibration.Markdown() << "\n";
  if (road_type.total > 0) {
    o << "road type accuracy: " << Pct(road_type.correct, road_type.total) << "\n\n";
    o << road_type.Markdown({"highway", "urban", "unknown", "error"}) << "\n";
  }
  if (light.total > 0) o << "light accuracy: " << Pct(light.correct, light.total) << "\n\n";
  if (traffic.total > 0) {
    o << "traffic class accuracy: " << Pct(traffic.correct, traffic.total) << "\n\n";
    o << traffic.Markdown({"light", "moderate", "heavy", "unknown"}) << "\n";
  }
  if (lanes.total > 0) {
    o << "lanes accuracy: " << Pct(lanes.correct, lanes.total) << "\n\n";
    o << lanes.Markdown({"1", "2", "3", "4"}) << "\n";
  }
  if (vehicle_frames > 0) {
    o << "vehicles ahead: mean absolute error " << vehicles_mean_abs_error
      << ", mean error (answer - truth) " << vehicles_mean_error << "\n\n";
  }
  if (fog_frames_with_truth > 0) {
    o << "fog visibility within a factor 1.5 of the truth: "
      << Pct(fog_visibility_within_1_5, fog_frames_with_truth) << ", median estimate/truth "
      << fog_visibility_ratio_median << "\n\n";
  }
  if (weather_by_group.size() > 1) {
    o << "| group | weather accuracy |\n|---|---:|\n";
    for (const auto& [g, c] : weather_by_group) {
      o << "| " << g << " | " << Pct(c.correct, c.total) << " |\n";
    }
    o << "\n";
  }
  return o.str();
}

}  // namespace scadas
