// The local scene analyser: classic image processing (OpenCV inside, no
// OpenCV types here) that turns one camera frame into SceneFacts.
//
// What it estimates, per frame:
//   - weather clear / rain / fog, and light day / night, with a confidence;
//   - visibility in metres: a Koschmieder fit of the dark channel along the
//     road (transmission exp(-beta*d), visibility 3.912/beta) on a flat-road
//     camera model, the horizon taken from the lane lines' vanishing point
//     when they are found;
//   - road type highway / urban, lanes visible, lane markings found;
//   - vehicles ahead and a traffic density class;
//   - pedestrians, with OpenCV's default HOG people detector, on urban frames
//     only and at one scale (people about 128 px tall or more at 640 px
//     width, i.e. the ones close enough to matter), to keep the cost low.
// The description is Describe(facts), so the same facts give the same words.
//
// Odd input never crashes it: undecodable bytes, truncated or tiny images
// (below kMinSide px) are kInvalidArgument with a message naming the problem;
// featureless frames (all black, all white) and truncated JPEGs that still
// decode give an answer with a low confidence (< 0.3).
//
// Weather is a calibrated classifier over the signals (vision/weather_model.hpp,
// docs/vision.md): weather_p are its probabilities, confidence the call's, and
// a frame unlike the ones it was fitted on is "unsure" (weather kUnknown).
//
// Thread-safety: one analyser per thread (it keeps a HOG detector).
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "scadas/core/scene_analyzer.hpp"
#include "scadas/core/status.hpp"

namespace scadas {

struct LocalSceneAnalyzerOptions {
  bool detect_pedestrians = true;  // run the HOG detector on urban frames
  // Run OpenCV on one thread (process-wide: cv::setNumThreads(1)). A frame
  // costs a few ms; worker threads cost more than they save on shared cores.
  bool single_threaded = true;
  // Keep freed frame buffers in the heap instead of returning them to the
  // kernel (process-wide glibc mallopt); saves the page faults of every frame.
  bool keep_buffers = true;
  // Camera model used to turn image rows into road distances. The defaults
  // match a typical dash camera (and the scadas renderer).
  double camera_height_m = 1.3;
  double horizontal_fov_deg = 70;
  double horizon_frac = 0.42;  // horizon row / height when no lane lines give it
};

// Smallest width or height the analyser accepts.
inline constexpr int kMinSide = 32;

// The raw measurements behind one analysis, for calibration and debugging
// (`scadas vision describe --signals`). Plain numbers; their meaning may change
// between versions.
struct SceneSignals {
  int width = 0, height = 0;      // decoded size, before the analyser's resize
  bool truncated = false;         // JPEG without its end marker
  double mean_luma = 0;           // 0..255
  double top_luma = 0;            // median luma of the top 15 % of rows, 0..255
  double contrast = 0;            // RMS contrast of the luma / 255
  double dark_channel = 0;        // mean dark channel / 255
  double airlight = 0;            // atmospheric light estimate / 255
  double saturation = 0;          // mean HSV saturation / 255
  double edge_density = 0;        // share of pixels with a strong gradient
  double haze_beta = 0;           // fitted extinction coefficient, 1/m
  double horizon_frac = 0;        // horizon row / height
  double rain_streaks = 0;        // share of pixels on thin near-vertical bright streaks
  double vertical_structure = 0;  // near-vertical edge share above the horizon
  double sky_frac = 0;            // smooth bright share above the horizon
  double streaks_slant = 0;       // thin bright streaks leaning left-down (640 px frame)
  double streaks_mirror = 0;      // the same, leaning right-down
  double side_structure = 0;      // upper side regions' difference from the sky, / 255
  double road_luma = 0;           // road surface in front, / 255
  double sky_saturation = 0;      // mean saturation above the horizon, / 255
  double blue_sky = 0;            // share of blue-sky pixels above the horizon
  double side_green = 0;          // share of vegetation-green pixels above the horizon
  // Rain cues that need no streaks (a wet road, a water film on the glass):
  double road_vertical = 0;  // road band: |gx| share of the gradient (reflections run down)
  double mirror_corr = 0;    // road band against the band above the horizon, flipped
  double road_glare = 0;     // road band pixels nearly as bright as the sky
  double fine_detail = 0;    // mean |Laplacian| / RMS contrast: low when blurred
  double sky_luma_std = 0;   // luma spread above the horizon / 255: low under flat grey
  double light_halo = 0;     // ring around the brightest pixels against them: high in fog
  double far_contrast =
      0;  // (p90 - p10) / (p90 + p10) of the band at the horizon: a veil lowers it
  double white_ground = 0;  // bottom quarter's share as bright as the frame's brightest, colourless
  bool night = false;
  bool featureless = false;
  // The weather classifier's view (vision/weather_model.hpp).
  double weather_novelty = 0;
  double dry_evidence = 0, open_air = 0;  // ClearAirEvidence (weather_model.hpp)
  double fog_score = 0, rain_score = 0, urban_score = 0;
  int marking_lines = 0;
  int vehicle_blobs = 0;
  double ms = 0;  // decode + analysis wall time
};

// Analyses one frame and also returns the signals behind the answer.
// `image` holds encoded bytes (JPEG, PNG, BMP, ...).
Result<SceneAnalysis> AnalyzeFrame(const std::string& image,
                                   const LocalSceneAnalyzerOptions& options, SceneSignals* signals);

// The SceneAnalyzer the agent uses by default.
std::unique_ptr<SceneAnalyzer> MakeLocalSceneAnalyzer(LocalSceneAnalyzerOptions options = {});

// Cost figures of `scadas vision bench`: each input is resized to
// width x height, encoded as JPEG (quality 90) in memory, then decoded and
// analysed `rounds` times; times are per frame, decode included.
struct VisionBenchResult {
  int frames = 0;
  double median_ms = 0, p90_ms = 0, mean_ms = 0, max_ms = 0;  // wall time
  double cpu_median_ms = 0;  // process CPU time: what the frame costs on an idle core
};
Result<VisionBenchResult> BenchLocalAnalyzer(const std::vector<std::string>& encoded_images,
                                             int width, int height, int rounds,
                                             const LocalSceneAnalyzerOptions& options = {});

}  // namespace scadas
