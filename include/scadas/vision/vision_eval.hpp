// Scoring a SceneAnalyzer against labelled frames: rendered frames with their
// ground truth (`scadas sim render`'s NNNN.jpg + NNNN.json) or photos listed
// in a labels CSV ($SCADAS_REALDATA/images/LABELS.csv).
//
// Used by `scadas vision eval` and by the vision accuracy tests. Not
// thread-safe (it drives one analyser).
//
// Besides the tables it keeps every frame's result (ImageResult: the
// per-image CSV and JSON), counts labels outside clear/rain/fog as unscored,
// and, given a planner, scores what the speed policy would plan after each
// frame: the dangerous misses (a wet or foggy road planned as dry and clear)
// and the clear photos that keep the clear plan, with the coverage curve
// (accuracy against the share of frames not unsure).
#pragma once

#include <functional>
#include <map>
#include <nlohmann/json_fwd.hpp>
#include <optional>
#include <string>
#include <vector>

#include "scadas/core/scene.hpp"
#include "scadas/core/scene_analyzer.hpp"
#include "scadas/core/status.hpp"
#include "scadas/vision/local_scene_analyzer.hpp"

namespace scadas {

struct LabelledFrame {
  std::string file;                // where the image is (also its name in reports)
  std::string bytes;               // encoded image; empty: read `file`
  std::string group;               // e.g. "highway-fog": reports count per group too
  std::string source;              // the folder it came from (a CSV's, a render's, a recording)
  std::optional<double> time_s;    // its time in a recording
  std::optional<Weather> weather;  // clear, rain or fog; unset: not scored
  std::string label;               // the weather label as written ("snow" is unscored)
  std::optional<RoadType> road_type;
  std::optional<Light> light;
  std::optional<Traffic> traffic;
  std::optional<double> visibility_m;  // exact truth (rendered frames only)
  std::optional<int> lanes;            // lanes in our direction (rendered frames)
  std::optional<int> vehicles_ahead;   // vehicles the truth counts (rendered frames)
  bool flagged = false;                // the labels doubt this frame (CSV `note`)
  std::string note;
};

// What reports call a folder: its own name ("images" for .../images/).
std::string SourceName(const std::string& dir);

// DIR/NNNN.jpg with DIR/NNNN.json ({"facts": SceneFacts, "visibility_m", ...}).
// The group is "<road>-<weather>" from the truth. Missing dir: kNotFound.
Result<std::vector<LabelledFrame>> ReadRenderedFrames(const std::string& dir);

// CSV with a header holding at least `file` and `weather` (a weather other
// than clear/rain/fog, e.g. "snow" or "night", is kept unscored); optional
// `road_type` (free text: "urban..." and "highway..." are scored, anything
// else is not) and `note` (non-empty marks the frame flagged, except notes
// that only say it duplicates another frame or describe the whole source).
// Files are relative to the CSV's folder, and the source is that folder's
// name. The group is the weather label.
Result<std::vector<LabelledFrame>> ReadLabelsCsv(const std::string& csv_path);

// A split file (data/vision/real_split.csv): a header `file,part`, files
// relative to the labels CSV's folder, parts such as "tune" and "heldout".
// Returns the frames of `frames` whose file the split puts in `part`; a frame
// the split does not list is in no part. Missing file: kNotFound.
Result<std::vector<LabelledFrame>> SelectSplitPart(const std::vector<LabelledFrame>& frames,
                                                   const std::string& split_csv,
                                                   const std::string& part);

// Rows are the truth, columns the answer.
struct Confusion {
  std::map<std::string, std::map<std::string, int>> cells;
  int correct = 0, total = 0;
  void Add(std::string_view truth, std::string_view answer);
  double Accuracy() const { return total > 0 ? static_cast<double>(correct) / total : 0; }
  // A Markdown table, rows and columns in the given order (others appended).
  std::string Markdown(const std::vector<std::string>& order) const;
};

// How far the weather probabilities can be taken at their word: frames
// binned by the top probability, each bin's mean of it against the share of
// frames whose top class is the truth (a reliability diagram).
struct ReliabilityBin {
  double lo = 0, hi = 0;  // confidence range [lo, hi)
  int frames = 0;
  double mean_confidence = 0, accuracy = 0;
};
struct WeatherCalibration {
  int frames = 0;                    // frames with a weather truth and an analysis
  std::vector<ReliabilityBin> bins;  // 10 bins of 0.1; empty bins included
  double ece = 0;           // expected calibration error: sum of |accuracy - confidence| by share
  double brier = 0;         // mean squared error of the three probabilities
  double log_loss = 0;      // mean -ln p(truth)
  int confident_wrong = 0;  // a wrong weather called at confidence >= 0.8
  int unsure = 0;           // frames the analyser called unsure
  std::string Markdown() const;
  nlohmann::json ToJson() const;
};

// What the speed policy plans after one frame: the scene belief (above this
// module) fed that frame alone, then its worst plausible reading. The caller
// hands the planner in (agent/frame_plan.hpp: OneFramePlanner).
struct FramePlan {
  Weather weather = Weather::kUnknown;
  std::optional<double> visibility_m;
  double speed_mph = 0;
  // A dry road whose visibility does not lower the speed: the plan a wet or
  // foggy road must never get.
  bool dry_and_clear = false;
};
using FramePlanner = std::function<FramePlan(const SceneAnalysis&)>;

// One frame's result, as the per-image CSV and JSON give it.
struct ImageResult {
  std::string file, source;
  std::optional<double> time_s;
  std::string truth;    // the label as written ("" unlabelled)
  bool scored = false;  // truth is clear, rain or fog
  bool flagged = false;
  std::string answer;  // the weather call, or "error"
  std::string error;
  WeatherProbabilities weather_p;
  double confidence = 0;
  std::optional<double> novelty;  // the weather model's novelty (local analyser)
  bool unsure = false;
  std::optional<FramePlan> plan;
  bool dangerous_miss = false;  // truth rain or fog, plan dry and clear
  bool clear_kept = false;      // truth clear, plan dry and clear
  nlohmann::json ToJson() const;
};

// One point of the coverage curve: frames not unsure and past `threshold`
// are kept (the rest would be unsure: no weather evidence, so never a dry
// plan); accuracy is over the kept frames.
struct CoveragePoint {
  std::string by;  // "confidence" (keep >= threshold) or "novelty" (keep <= threshold)
  double threshold = 0;
  int frames = 0, kept = 0, correct = 0;
  int dangerous_misses = 0, clear_frames = 0, clear_kept = 0;  // with a planner
  double Coverage() const { return frames > 0 ? static_cast<double>(kept) / frames : 0; }
  double Accuracy() const { return kept > 0 ? static_cast<double>(correct) / kept : 0; }
};

// The headline figures of one source (a CSV's folder, a render, a recording).
struct SourceSummary {
  int frames = 0, errors = 0, scored = 0, correct = 0, unscored = 0, unsure = 0;
  int wet_frames = 0, dangerous_misses = 0;  // truth rain or fog
  int clear_frames = 0, clear_kept = 0;      // truth clear
};

struct VisionEvalOptions {
  bool include_flagged = true;
  FramePlanner plan;      // empty: no plans, no dangerous-miss line
  std::string plan_note;  // how the plan was made, for the report
};

struct VisionEval {
  Confusion weather, road_type, light, traffic, lanes;
  int vehicle_frames = 0;
  double vehicles_mean_abs_error = 0, vehicles_mean_error = 0;  // answer - truth
  int frames = 0, errors = 0;              // errors: analyser returned an error
  int fog_frames_with_truth = 0;           // fog frames with a true visibility
  int fog_visibility_within_1_5 = 0;       // estimate within a factor 1.5
  double fog_visibility_ratio_median = 0;  // estimate / truth
  double median_confidence = 0;
  std::map<std::string, Confusion> weather_by_group;
  WeatherCalibration calibration;
  std::vector<ImageResult> images;
  std::map<std::string, int> unscored_labels;  // label -> frames ("" unlabelled)
  int unscored = 0;
  bool planned = false;
  std::string plan_note;
  int wet_frames = 0, dangerous_misses = 0, clear_frames = 0, clear_kept = 0;
  std::map<std::string, SourceSummary> by_source;
  std::vector<CoveragePoint> coverage;
  nlohmann::json ToJson() const;  // with "images", one object a frame
  std::string Markdown() const;   // the tables the README shows
  // One row a frame (header first), for a spreadsheet: source, file, time_s,
  // truth, scored, answer, p_clear, p_rain, p_fog, confidence, novelty,
  // unsure, plan_weather, plan_visibility_m, plan_speed_mph, dangerous_miss,
  // clear_kept, flagged, error.
  std::string PerImageCsv() const;
};

// Runs `analyzer` on every frame (flagged ones only if include_flagged).
VisionEval EvaluateFrames(const std::vector<LabelledFrame>& frames, SceneAnalyzer& analyzer,
                          bool include_flagged = true);
VisionEval EvaluateFrames(const std::vector<LabelledFrame>& frames, SceneAnalyzer& analyzer,
                          const VisionEvalOptions& options);
// The local analyser, with its novelty in the results and the novelty sweep
// in the coverage curve.
VisionEval EvaluateFramesLocal(const std::vector<LabelledFrame>& frames,
                               const LocalSceneAnalyzerOptions& analyzer,
                               const VisionEvalOptions& options);

}  // namespace scadas
