// Scoring an analyser on labelled frames (scadas/vision_eval.hpp): the
// accuracy tables and the weather calibration. Reading the frames and their
// labels is in labelled_frames.cpp.
#include "scadas/vision/vision_eval.hpp"

#include <algorithm>
#include <cmath>
#include <functional>
#include <nlohmann/json.hpp>
#include <set>
#include <sstream>

#include "scadas/core/file_bytes.hpp"
#include "scadas/core/road_conditions.hpp"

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
    const std::vector<double>& p = a.weather_p.p;
    const int n = static_cast<int>(p.size());
    int top = 0;
    for (int k = 1; k < n; ++k) {
      if (p[k] > p[top]) top = k;
    }
    const int bin = std::clamp(static_cast<int>(p[top] * kBins), 0, kBins - 1);
    ++n_[bin];
    conf_[bin] += p[top];
    if (WeatherAt(top) == truth) ++hit_[bin];
    for (int k = 0; k < n; ++k) brier_ += std::pow(p[k] - (WeatherAt(k) == truth ? 1.0 : 0.0), 2);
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
    << Fixed3(brier) << ", log loss " << Fixed3(log_loss)
    << "; wrong weather at confidence >= 0.8: " << confident_wrong << "; unsure: " << unsure
    << "\n\n";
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
  return {{"frames", frames},
          {"ece", ece},
          {"brier", brier},
          {"log_loss", log_loss},
          {"confident_wrong", confident_wrong},
          {"unsure", unsure},
          {"bins", bs}};
}

namespace {

// Analyses one frame's bytes; sets *novelty when the analyser gives one.
using AnalyzeFn =
    std::function<Result<SceneAnalysis>(const std::string& bytes, std::optional<double>* novelty)>;

// The coverage curve: for each threshold, which frames would stay sure.
void AddCoverage(const std::vector<ImageResult>& images, const std::string& by,
                 const std::vector<double>& thresholds, std::vector<CoveragePoint>* out) {
  for (double th : thresholds) {
    CoveragePoint c;
    c.by = by;
    c.threshold = th;
    for (const ImageResult& r : images) {
      if (!r.scored) continue;
      ++c.frames;
      if (r.truth == "clear") ++c.clear_frames;
      bool keep = r.error.empty() && !r.unsure;
      if (by == "confidence") keep = keep && r.confidence >= th;
      if (by == "novelty") keep = keep && r.novelty && *r.novelty <= th;
      if (!keep) continue;  // unsure: no weather evidence, so a wet road stays possible
      ++c.kept;
      if (r.answer == r.truth) ++c.correct;
      if (r.dangerous_miss) ++c.dangerous_misses;
      if (r.clear_kept) ++c.clear_kept;
    }
    out->push_back(c);
  }
}

VisionEval Evaluate(const std::vector<LabelledFrame>& frames, const AnalyzeFn& analyze,
                    const VisionEvalOptions& options) {
  VisionEval ev;
  ev.planned = static_cast<bool>(options.plan);
  ev.plan_note = options.plan_note;
  CalibrationCounter calibration;
  std::vector<double> ratios, confidences;
  for (const LabelledFrame& lf : frames) {
    if (lf.flagged && !options.include_flagged) continue;
    ++ev.frames;
    // Only the table's weathers are scored; an unknown truth is no truth.
    std::optional<Weather> truth;
    if (lf.weather && *lf.weather != Weather::kUnknown) truth = *lf.weather;
    ImageResult img;
    img.file = lf.file;
    img.source = lf.source;
    img.time_s = lf.time_s;
    img.truth = truth ? std::string(ToString(*truth)) : lf.label;
    img.scored = truth.has_value();
    img.flagged = lf.flagged;
    SourceSummary& src = ev.by_source[lf.source];
    ++src.frames;
    if (img.scored) {
      ++src.scored;
      if (*truth == Weather::kClear) {
        ++src.clear_frames;
        ++ev.clear_frames;
      } else {
        ++src.wet_frames;
        ++ev.wet_frames;
      }
    } else {
      ++src.unscored;
      ++ev.unscored;
      ++ev.unscored_labels[lf.label];
    }
    std::string bytes = lf.bytes;
    if (bytes.empty()) {
      Result<std::string> b = ReadFileBytes(lf.file);
      if (b.ok()) bytes = std::move(*b);
    }
    Result<SceneAnalysis> a = analyze(bytes, &img.novelty);
    if (!a.ok()) {
      ++ev.errors;
      ++src.errors;
      img.answer = "error";
      img.error = a.status().message();
      ev.images.push_back(std::move(img));
      // An error counts as a wrong answer everywhere.
      if (truth) ev.weather.Add(ToString(*truth), "error");
      if (lf.road_type) ev.road_type.Add(ToString(*lf.road_type), "error");
      continue;
    }
    const SceneFacts& f = a->facts;
    img.answer = std::string(ToString(f.weather));
    img.weather_p = a->weather_p;
    img.confidence = a->confidence;
    img.unsure = a->unsure;
    if (a->unsure) ++src.unsure;
    if (options.plan) {
      img.plan = options.plan(*a);
      if (img.scored && img.plan->dry_and_clear) {
        if (*truth == Weather::kClear) {
          img.clear_kept = true;
          ++ev.clear_kept;
          ++src.clear_kept;
        } else {
          img.dangerous_miss = true;
          ++ev.dangerous_misses;
          ++src.dangerous_misses;
        }
      }
    }
    confidences.push_back(a->confidence);
    if (truth) {
      if (f.weather == *truth) ++src.correct;
      ev.weather.Add(ToString(*truth), ToString(f.weather));
      ev.weather_by_group[lf.group].Add(ToString(*truth), ToString(f.weather));
      calibration.Add(*a, *truth);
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
    if (truth && *truth == Weather::kFog && lf.visibility_m && *lf.visibility_m > 0) {
      ++ev.fog_frames_with_truth;
      double r = f.visibility_m ? *f.visibility_m / *lf.visibility_m : 0;
      ratios.push_back(r);
      if (r >= 1 / 1.5 && r <= 1.5) ++ev.fog_visibility_within_1_5;
    }
    ev.images.push_back(std::move(img));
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
  // The curve: as shipped (threshold 0), then stricter confidence floors;
  // with novelties, ceilings at their quantiles (keep the most familiar).
  AddCoverage(ev.images, "confidence", {0, 0.5, 0.6, 0.7, 0.8, 0.9, 0.95}, &ev.coverage);
  std::vector<double> novelties;
  for (const ImageResult& r : ev.images) {
    if (r.scored && r.novelty) novelties.push_back(*r.novelty);
  }
  if (!novelties.empty()) {
    std::sort(novelties.begin(), novelties.end());
    std::vector<double> ths;
    for (double q : {1.0, 0.9, 0.8, 0.7, 0.6, 0.5}) {
      const size_t k = static_cast<size_t>(std::ceil(q * novelties.size())) - 1;
      ths.push_back(novelties[std::min(k, novelties.size() - 1)]);
    }
    AddCoverage(ev.images, "novelty", ths, &ev.coverage);
  }
  return ev;
}

}  // namespace

VisionEval EvaluateFrames(const std::vector<LabelledFrame>& frames, SceneAnalyzer& analyzer,
                          bool include_flagged) {
  VisionEvalOptions o;
  o.include_flagged = include_flagged;
  return EvaluateFrames(frames, analyzer, o);
}

VisionEval EvaluateFrames(const std::vector<LabelledFrame>& frames, SceneAnalyzer& analyzer,
                          const VisionEvalOptions& options) {
  return Evaluate(
      frames,
      [&analyzer](const std::string& bytes, std::optional<double>*) {
        return analyzer.Analyze(bytes);
      },
      options);
}

VisionEval EvaluateFramesLocal(const std::vector<LabelledFrame>& frames,
                               const LocalSceneAnalyzerOptions& analyzer,
                               const VisionEvalOptions& options) {
  return Evaluate(
      frames,
      [&analyzer](const std::string& bytes, std::optional<double>* novelty) {
        SceneSignals signals;
        Result<SceneAnalysis> a = AnalyzeFrame(bytes, analyzer, &signals);
        if (a.ok()) *novelty = signals.weather_novelty;
        return a;
      },
      options);
}

namespace {

nlohmann::json PlanJson(const FramePlan& p) {
  return {{"weather", ToString(p.weather)},
          {"visibility_m", p.visibility_m ? nlohmann::json(*p.visibility_m) : nlohmann::json()},
          {"speed_mph", p.speed_mph},
          {"dry_and_clear", p.dry_and_clear}};
}

nlohmann::json PlanJson(const VisionEval& ev) {
  if (!ev.planned) return nullptr;
  nlohmann::json misses = nlohmann::json::array();
  for (const ImageResult& r : ev.images) {
    if (r.dangerous_miss) misses.push_back(r.file);
  }
  return {{"how", ev.plan_note},
          {"wet_frames", ev.wet_frames},
          {"dangerous_misses", ev.dangerous_misses},
          {"dangerous_miss_files", misses},
          {"clear_frames", ev.clear_frames},
          {"clear_kept", ev.clear_kept}};
}

// RFC 4180: quoted when it holds a comma, a quote or a line break.
std::string CsvField(const std::string& v) {
  if (v.find_first_of(",\"\n\r") == std::string::npos) return v;
  std::string q = "\"";
  for (char c : v) q += c == '"' ? std::string("\"\"") : std::string(1, c);
  return q + "\"";
}

std::string Num(double v, int digits = 3) {
  std::ostringstream o;
  o.setf(std::ios::fixed);
  o.precision(digits);
  o << v;
  return o.str();
}

// The unscored labels, the dangerous misses, the sources and the coverage curve.
std::string PlanMarkdown(const VisionEval& ev) {
  std::ostringstream o;
  if (ev.unscored > 0) {
    o << "unscored: " << ev.unscored << " frame(s) without a " << JoinWeatherWords("/", "/")
      << " label (not in the tables above):";
    for (const auto& [label, n] : ev.unscored_labels) {
      o << " " << (label.empty() ? "(unlabelled)" : label) << " " << n;
    }
    o << "\n";
    int listed = 0;
    for (const ImageResult& r : ev.images) {
      if (r.scored || r.truth.empty() || ++listed > 20) continue;
      o << "- " << r.file << ": " << r.truth << ", read " << r.answer << "\n";
    }
    o << "\n";
  }
  if (ev.planned) {
    o << "plan after one frame (" << ev.plan_note << "):\n\n";
    o << "- dangerous misses (truth " << JoinWeatherWords(", ", " or ", true)
      << ", plan dry and clear): " << ev.dangerous_misses << " of " << ev.wet_frames
      << " wet or foggy frames";
    std::string sep = ": ";
    for (const ImageResult& r : ev.images) {
      if (!r.dangerous_miss) continue;
      o << sep << r.file << " (" << r.truth << ", read " << r.answer << " at "
        << Num(r.confidence, 2) << ")";
      sep = ", ";
    }
    o << "\n- clear photos that keep the clear plan: " << Pct(ev.clear_kept, ev.clear_frames)
      << "\n\n";
  }
  if (ev.by_source.size() > 1 || ev.planned) {
    o << "| source | frames | weather | unsure | dangerous misses | clear plan kept | unscored |"
         "\n|---|---:|---:|---:|---:|---:|---:|\n";
    for (const auto& [name, s] : ev.by_source) {
      o << "| " << (name.empty() ? "(none)" : name) << " | " << s.frames << " | "
        << Pct(s.correct, s.scored) << " | " << s.unsure << " | ";
      if (ev.planned) {
        o << s.dangerous_misses << "/" << s.wet_frames << " | " << s.clear_kept << "/"
          << s.clear_frames;
      } else {
        o << "- | -";
      }
      o << " | " << s.unscored << " |\n";
    }
    o << "\n";
  }
  if (!ev.coverage.empty() && ev.coverage.front().frames > 0) {
    o << "coverage curve (frames kept as sure, and their accuracy; threshold 0 is as shipped):\n\n"
      << "| keep | coverage | accuracy |"
      << (ev.planned ? " dangerous misses | clear plan kept |" : "") << "\n|---|---:|---:|"
      << (ev.planned ? "---:|---:|" : "") << "\n";
    for (const CoveragePoint& c : ev.coverage) {
      o << "| " << c.by << (c.by == "novelty" ? " <= " : " >= ") << Num(c.threshold, 2) << " | "
        << Pct(c.kept, c.frames) << " | " << Pct(c.correct, c.kept) << " |";
      if (ev.planned) {
        o << " " << c.dangerous_misses << " | " << c.clear_kept << "/" << c.clear_frames << " |";
      }
      o << "\n";
    }
    o << "\n";
  }
  return o.str();
}
}  // namespace

nlohmann::json ImageResult::ToJson() const {
  nlohmann::json j{{"file", file},     {"source", source}, {"truth", truth},
                   {"scored", scored}, {"answer", answer}, {"flagged", flagged}};
  if (time_s) j["time_s"] = *time_s;
  if (!error.empty()) {
    j["error"] = error;
    return j;
  }
  j["weather_p"] = weather_p;
  j["confidence"] = confidence;
  j["novelty"] = novelty ? nlohmann::json(*novelty) : nlohmann::json();
  j["unsure"] = unsure;
  if (plan) {
    j["plan"] = PlanJson(*plan);
    j["dangerous_miss"] = dangerous_miss;
    j["clear_kept"] = clear_kept;
  }
  return j;
}

std::string VisionEval::PerImageCsv() const {
  std::ostringstream o;
  o << "source,file,time_s,truth,scored,answer,";
  for (const WeatherRow& w : WeatherTable()) o << "p_" << w.word << ",";
  o << "confidence,novelty,unsure,"
       "plan_weather,plan_visibility_m,plan_speed_mph,dangerous_miss,clear_kept,flagged,error\n";
  for (const ImageResult& r : images) {
    const bool ok = r.error.empty();
    o << CsvField(r.source) << "," << CsvField(r.file) << "," << (r.time_s ? Num(*r.time_s, 2) : "")
      << "," << CsvField(r.truth) << "," << (r.scored ? 1 : 0) << "," << r.answer << ",";
    if (ok) {
      for (double p : r.weather_p.p) o << Num(p) << ",";
      o << Num(r.confidence) << "," << (r.novelty ? Num(*r.novelty) : "") << ","
        << (r.unsure ? 1 : 0) << ",";
    } else {
      o << std::string(WeatherCount() + 3, ',');  // the probabilities, confidence, novelty, unsure
    }
    if (ok && r.plan) {
      o << ToString(r.plan->weather) << ","
        << (r.plan->visibility_m ? Num(*r.plan->visibility_m, 0) : "") << ","
        << Num(r.plan->speed_mph, 0) << "," << (r.dangerous_miss ? 1 : 0) << ","
        << (r.clear_kept ? 1 : 0) << ",";
    } else {
      o << ",,,,,";
    }
    o << (r.flagged ? 1 : 0) << "," << CsvField(r.error) << "\n";
  }
  return o.str();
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
  nlohmann::json sources = nlohmann::json::object();
  for (const auto& [name, s] : by_source) {
    sources[name] = {{"frames", s.frames},
                     {"errors", s.errors},
                     {"scored", s.scored},
                     {"correct", s.correct},
                     {"unscored", s.unscored},
                     {"unsure", s.unsure},
                     {"wet_frames", s.wet_frames},
                     {"dangerous_misses", s.dangerous_misses},
                     {"clear_frames", s.clear_frames},
                     {"clear_kept", s.clear_kept}};
  }
  nlohmann::json curve = nlohmann::json::array();
  for (const CoveragePoint& c : coverage) {
    nlohmann::json p{{"by", c.by},
                     {"threshold", c.threshold},
                     {"frames", c.frames},
                     {"kept", c.kept},
                     {"coverage", c.Coverage()},
                     {"correct", c.correct},
                     {"accuracy", c.Accuracy()}};
    if (planned) {
      p["dangerous_misses"] = c.dangerous_misses;
      p["clear_frames"] = c.clear_frames;
      p["clear_kept"] = c.clear_kept;
    }
    curve.push_back(std::move(p));
  }
  nlohmann::json imgs = nlohmann::json::array();
  for (const ImageResult& r : images) imgs.push_back(r.ToJson());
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
          {"calibration", calibration.ToJson()},
          {"unscored", {{"frames", unscored}, {"labels", unscored_labels}}},
          {"plan", PlanJson(*this)},
          {"by_source", sources},
          {"coverage", curve},
          {"images", imgs}};
}

std::string VisionEval::Markdown() const {
  std::ostringstream o;
  o << "frames: " << frames << ", analyser errors: " << errors << "\n\n";
  o << "weather accuracy: " << Pct(weather.correct, weather.total) << "\n\n";
  std::vector<std::string> labels = WeatherWords();
  labels.insert(labels.end(), {"unknown", "error"});
  o << weather.Markdown(labels) << "\n";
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
  o << PlanMarkdown(*this);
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
