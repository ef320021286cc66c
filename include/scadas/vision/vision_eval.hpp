// Scoring a SceneAnalyzer against labelled frames: rendered frames with their
// ground truth (`scadas sim render`'s NNNN.jpg + NNNN.json) or photos listed
// in a labels CSV ($SCADAS_REALDATA/images/LABELS.csv).
//
// Used by `scadas vision eval` and by the vision accuracy tests. Not
// thread-safe (it drives one analyser).
#pragma once

#include <map>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "scadas/core/scene.hpp"
#include "scadas/core/scene_analyzer.hpp"
#include "scadas/core/status.hpp"

namespace scadas {

struct LabelledFrame {
  std::string file;                // where the image is (also its name in reports)
  std::string bytes;               // encoded image; empty: read `file`
  std::string group;               // e.g. "highway-fog": reports count per group too
  std::optional<Weather> weather;  // unset: not scored
  std::optional<RoadType> road_type;
  std::optional<Light> light;
  std::optional<Traffic> traffic;
  std::optional<double> visibility_m;  // exact truth (rendered frames only)
  std::optional<int> lanes;            // lanes in our direction (rendered frames)
  std::optional<int> vehicles_ahead;   // vehicles the truth counts (rendered frames)
  bool flagged = false;                // the labels doubt this frame (CSV `note`)
  std::string note;
};

// DIR/NNNN.jpg with DIR/NNNN.json ({"facts": SceneFacts, "visibility_m", ...}).
// The group is "<road>-<weather>" from the truth. Missing dir: kNotFound.
Result<std::vector<LabelledFrame>> ReadRenderedFrames(const std::string& dir);

// CSV with a header holding at least `file` and `weather`; optional
// `road_type` (free text: "urban..." and "highway..." are scored, anything
// else is not) and `note` (non-empty marks the frame flagged, except notes
// that only say it duplicates another frame or describe the whole source).
// Files are relative to the CSV's folder. The group is the weather label.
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
  int frames = 0;  // frames with a weather truth and an analysis
  std::vector<ReliabilityBin> bins;  // 10 bins of 0.1; empty bins included
  double ece = 0;       // expected calibration error: sum of |accuracy - confidence| by share
  double brier = 0;     // mean squared error of the three probabilities
  double log_loss = 0;  // mean -ln p(truth)
  int confident_wrong = 0;  // a wrong weather called at confidence >= 0.8
  int unsure = 0;           // frames the analyser called unsure
  std::string Markdown() const;
  nlohmann::json ToJson() const;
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
  nlohmann::json ToJson() const;
  std::string Markdown() const;  // the tables the README shows
};

// Runs `analyzer` on every frame (flagged ones only if include_flagged).
VisionEval EvaluateFrames(const std::vector<LabelledFrame>& frames, SceneAnalyzer& analyzer,
                          bool include_flagged = true);

}  // namespace scadas
