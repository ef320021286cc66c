// scadas vision describe IMAGE|VIDEO|DIR... : SceneFacts and description per
//   image (a recorded drive: per frame, with its time).
// scadas vision eval --labels CSV... | --rendered DIR... | --recording R... :
//   accuracy, calibration, the plan after each frame, per-image results.
// scadas vision bench IMAGE|DIR... : cost per frame (decode + analysis).
#include <algorithm>
#include <filesystem>
#include <fstream>
#include <iomanip>
#include <iostream>
#include <memory>
#include <nlohmann/json.hpp>
#include <sstream>

#include "cli_common.hpp"
#include "cmd_vision_train.hpp"
#include "scadas/agent/frame_plan.hpp"
#include "scadas/core/file_bytes.hpp"
#include "scadas/core/road_conditions.hpp"
#include "scadas/vision/drive_recording.hpp"
#include "scadas/vision/local_scene_analyzer.hpp"
#include "scadas/vision/vision_eval.hpp"

namespace scadas::cli {
namespace {

struct DescribeOptions {
  std::vector<std::string> files;
  bool signals = false;
  bool no_pedestrians = false;
  DriveRecordingOptions recording;
};

struct VisionEvalFlags {
  std::vector<std::string> rendered;
  std::vector<std::string> labels;
  std::vector<std::string> recordings;
  std::string truth;  // the weather of every --recording frame without its own
  std::string split, part;
  std::string per_image;  // CSV path
  bool no_flagged = false;
  DriveRecordingOptions recording;
};

struct VisionBenchFlags {
  std::vector<std::string> inputs;
  int width = 640, height = 360, rounds = 5;
  bool no_pedestrians = false;
};

nlohmann::json SignalsJson(const SceneSignals& s) {
  return {{"width", s.width},
          {"height", s.height},
          {"truncated", s.truncated},
          {"mean_luma", s.mean_luma},
          {"top_luma", s.top_luma},
          {"contrast", s.contrast},
          {"dark_channel", s.dark_channel},
          {"airlight", s.airlight},
          {"saturation", s.saturation},
          {"edge_density", s.edge_density},
          {"haze_beta", s.haze_beta},
          {"horizon_frac", s.horizon_frac},
          {"rain_streaks", s.rain_streaks},
          {"vertical_structure", s.vertical_structure},
          {"sky_frac", s.sky_frac},
          {"streaks_slant", s.streaks_slant},
          {"streaks_mirror", s.streaks_mirror},
          {"side_structure", s.side_structure},
          {"road_luma", s.road_luma},
          {"sky_saturation", s.sky_saturation},
          {"side_green", s.side_green},
          {"road_vertical", s.road_vertical},
          {"mirror_corr", s.mirror_corr},
          {"road_glare", s.road_glare},
          {"fine_detail", s.fine_detail},
          {"sky_luma_std", s.sky_luma_std},
          {"light_halo", s.light_halo},
          {"blue_sky", s.blue_sky},
          {"far_contrast", s.far_contrast},
          {"white_ground", s.white_ground},
          {"dry_evidence", s.dry_evidence},
          {"open_air", s.open_air},
          {"weather_novelty", s.weather_novelty},
          {"fog_score", s.fog_score},
          {"rain_score", s.rain_score},
          {"urban_score", s.urban_score},
          {"marking_lines", s.marking_lines},
          {"vehicle_blobs", s.vehicle_blobs},
          {"ms", s.ms}};
}

Result<std::string> ReadImageFile(const std::string& path) {
  std::error_code ec;
  if (std::filesystem::is_directory(path, ec)) {
    return Status::InvalidArgument("is a directory, not an image");
  }
  return ReadFileBytes(path);
}

// One line of `vision describe`: an image, or a frame of a recorded drive.
struct DescribeInput {
  std::string file;
  std::optional<double> time_s;
  Result<std::string> bytes = Status::Internal("not read");
};

// Prints one input's analysis; true when it could be analysed.
bool DescribeOne(const GlobalOptions& g, const DescribeOptions& o,
                 const LocalSceneAnalyzerOptions& options, const DescribeInput& in) {
  nlohmann::json line{{"file", in.file}};
  if (in.time_s) line["time_s"] = *in.time_s;
  SceneSignals signals;
  Result<SceneAnalysis> a = in.bytes.ok() ? AnalyzeFrame(*in.bytes, options, &signals)
                                          : Result<SceneAnalysis>(in.bytes.status());
  if (a.ok()) {
    line["facts"] = a->facts;
    line["confidence"] = a->confidence;
    line["weather_p"] = a->weather_p;
    line["unsure"] = a->unsure;
    line["description"] = a->description;
    if (o.signals) line["signals"] = SignalsJson(signals);
  } else {
    line["error"] = a.status().message();
  }
  std::ostringstream at;
  if (in.time_s) at << " at " << std::fixed << std::setprecision(2) << *in.time_s << " s";
  if (g.json) {
    std::cout << line.dump() << "\n";
  } else if (a.ok()) {
    std::cout << in.file << at.str() << ": " << a->description << " (confidence " << std::fixed
              << std::setprecision(2) << a->confidence;
    for (const WeatherRow& r : WeatherTable())
      std::cout << (r.index == 0 ? "; " : ", ") << r.word << " " << a->weather_p.p[r.index];
    std::cout << (a->unsure ? "; unsure" : "") << ")\n";
    if (o.signals) std::cout << "  signals " << line["signals"].dump() << "\n";
  } else {
    std::cout << in.file << at.str() << ": error: " << a.status().message() << "\n";
  }
  return a.ok();
}

int RunDescribe(const GlobalOptions& g, const DescribeOptions& o) {
  LocalSceneAnalyzerOptions options;
  options.detect_pedestrians = !o.no_pedestrians;
  int ok = 0, inputs = 0;
  for (const std::string& file : o.files) {
    if (!LooksLikeRecording(file)) {
      ++inputs;
      ok += DescribeOne(g, o, options, {file, std::nullopt, ReadImageFile(file)}) ? 1 : 0;
      continue;
    }
    // A recorded drive: one line a frame, with its time.
    Result<std::unique_ptr<DriveRecording>> rec = DriveRecording::Open(file, o.recording);
    if (!rec.ok()) {
      ++inputs;
      DescribeOne(g, o, options, {file, std::nullopt, rec.status()});
      continue;
    }
    while (true) {
      Result<std::optional<RecordedFrame>> f = (*rec)->Next();
      if (!f.ok()) {
        ++inputs;
        DescribeOne(g, o, options, {file, std::nullopt, f.status()});
        break;
      }
      if (!*f) break;
      ++inputs;
      ok += DescribeOne(g, o, options, {(*f)->name, (*f)->time_s, std::move((*f)->jpeg)}) ? 1 : 0;
    }
  }
  std::cout.flush();
  if (ok == 0) {
    std::cerr << "scadas: error: none of the " << inputs << " input(s) could be analysed\n";
    return kExitBadInput;
  }
  return kExitOk;
}

// Files given directly, plus the .jpg/.jpeg/.png files of given directories.
std::vector<std::string> ExpandInputs(const std::vector<std::string>& inputs) {
  std::vector<std::string> out;
  for (const std::string& in : inputs) {
    std::error_code ec;
    if (!std::filesystem::is_directory(in, ec)) {
      out.push_back(in);
      continue;
    }
    std::vector<std::string> found;
    for (const auto& e : std::filesystem::recursive_directory_iterator(in, ec)) {
      std::string ext = e.path().extension().string();
      std::transform(ext.begin(), ext.end(), ext.begin(), ::tolower);
      if (e.is_regular_file() && (ext == ".jpg" || ext == ".jpeg" || ext == ".png")) {
        found.push_back(e.path().string());
      }
    }
    std::sort(found.begin(), found.end());
    out.insert(out.end(), found.begin(), found.end());
  }
  return out;
}

int RunVisionBench(const GlobalOptions& g, const VisionBenchFlags& o) {
  std::vector<std::string> encoded;
  for (const std::string& f : ExpandInputs(o.inputs)) {
    Result<std::string> b = ReadFileBytes(f);
    if (b.ok()) encoded.push_back(std::move(*b));
  }
  LocalSceneAnalyzerOptions options;
  options.detect_pedestrians = !o.no_pedestrians;
  Result<VisionBenchResult> r = BenchLocalAnalyzer(encoded, o.width, o.height, o.rounds, options);
  if (!r.ok()) return Fail(r.status().message());
  if (g.json) {
    std::cout << nlohmann::json{{"frames", r->frames}, {"width", o.width},
                                {"height", o.height},  {"median_ms", r->median_ms},
                                {"p90_ms", r->p90_ms}, {"mean_ms", r->mean_ms},
                                {"max_ms", r->max_ms}, {"cpu_median_ms", r->cpu_median_ms}}
                     .dump()
              << "\n";
  } else {
    std::cout << std::fixed << std::setprecision(2) << r->frames << " frames of " << o.width << "x"
              << o.height << " (decode + analysis): median " << r->median_ms << " ms, p90 "
              << r->p90_ms << " ms, mean " << r->mean_ms << " ms, max " << r->max_ms
              << " ms; CPU time median " << r->cpu_median_ms << " ms\n";
  }
  return kExitOk;
}

// The frames of a recorded drive as labelled frames: the truth from the
// folder's index.csv, else `truth` ("" leaves them unscored).
Status AddRecording(const std::string& path, const DriveRecordingOptions& options,
                    const std::string& truth, std::vector<LabelledFrame>* out) {
  Result<std::unique_ptr<DriveRecording>> rec = DriveRecording::Open(path, options);
  if (!rec.ok()) return rec.status();
  Weather given = Weather::kUnknown;
  if (!truth.empty() && (!ParseWeather(truth, &given) || given == Weather::kUnknown)) {
    return Status::InvalidArgument("--truth must be " + JoinWeatherWords(", ", " or ") + ", got '" +
                                   truth + "'");
  }
  const std::string source = std::filesystem::path(path).filename().string().empty()
                                 ? SourceName(path)
                                 : std::filesystem::path(path).filename().string();
  while (true) {
    Result<std::optional<RecordedFrame>> f = (*rec)->Next();
    if (!f.ok()) return f.status();
    if (!*f) return Status::Ok();
    LabelledFrame lf;
    lf.file = (*f)->name;
    lf.bytes = std::move((*f)->jpeg);
    lf.source = source;
    lf.time_s = (*f)->time_s;
    lf.label = (*f)->truth_label.empty() ? truth : (*f)->truth_label;
    if ((*f)->truth) {
      lf.weather = (*f)->truth;
    } else if ((*f)->truth_label.empty() && given != Weather::kUnknown) {
      lf.weather = given;
    }
    lf.group = lf.weather ? std::string(ToString(*lf.weather)) : "unscored";
    if (lf.bytes.empty()) lf.bytes = " ";  // never read `file`: it names a frame, not a path
    out->push_back(std::move(lf));
  }
}

int RunVisionEval(const GlobalOptions& g, const VisionEvalFlags& o) {
  if (o.rendered.empty() && o.labels.empty() && o.recordings.empty()) {
    return Fail("vision eval: give --rendered DIR, --labels CSV and/or --recording VIDEO|DIR");
  }
  if (o.split.empty() != o.part.empty())
    return Fail("vision eval: give --split and --part together");
  if (!o.truth.empty() && o.recordings.empty())
    return Fail("vision eval: --truth is for --recording");
  std::vector<LabelledFrame> frames;
  for (const std::string& dir : o.rendered) {
    Result<std::vector<LabelledFrame>> r = ReadRenderedFrames(dir);
    if (!r.ok()) return Fail(r.status().message());
    frames.insert(frames.end(), r->begin(), r->end());
  }
  for (const std::string& csv : o.labels) {
    Result<std::vector<LabelledFrame>> r = ReadLabelsCsv(csv);
    if (!r.ok()) return Fail(r.status().message());
    if (!o.split.empty()) {
      r = SelectSplitPart(*r, o.split, o.part);
      if (!r.ok()) return Fail(r.status().message());
    }
    frames.insert(frames.end(), r->begin(), r->end());
  }
  for (const std::string& rec : o.recordings) {
    if (Status s = AddRecording(rec, o.recording, o.truth, &frames); !s.ok()) {
      return Fail(s.message());
    }
  }
  VisionEvalOptions options;
  options.include_flagged = !o.no_flagged;
  options.plan = OneFramePlanner();
  options.plan_note = kOneFramePlanNote;
  const VisionEval ev = EvaluateFramesLocal(frames, LocalSceneAnalyzerOptions{}, options);
  if (!o.per_image.empty()) {
    std::ofstream csv(o.per_image, std::ios::binary);
    csv << ev.PerImageCsv();
    if (!csv) return Fail("vision eval: cannot write " + o.per_image);
  }
  if (g.json) {
    std::cout << ev.ToJson().dump() << "\n";
  } else {
    std::cout << ev.Markdown();
    if (!o.per_image.empty()) std::cout << "per-image results: " << o.per_image << "\n";
  }
  return kExitOk;
}

}  // namespace

namespace {

void AddRecordingFlags(CLI::App* app, DriveRecordingOptions* o) {
  app->add_option("--fps", o->fps, "A folder of frames without index.csv: frames a second")
      ->check(CLI::Range(0.001, 1000.0))
      ->capture_default_str();
  app->add_option("--sample-hz", o->sample_hz, "A video: frames a second read from it")
      ->check(CLI::Range(0.001, 1000.0))
      ->capture_default_str();
}

}  // namespace

void RegisterVision(CLI::App& app, const GlobalOptions& g, Runner* run) {
  CLI::App* vision = app.add_subcommand("vision", "Describe road photos as SceneFacts");
  vision->require_subcommand(1);

  auto d = std::make_shared<DescribeOptions>();
  CLI::App* describe = vision->add_subcommand(
      "describe",
      "Print SceneFacts, confidence and description per image, or per frame of a video or a "
      "folder of frames (with its time); with --json one line each, "
      "{\"file\",\"time_s\"?,\"facts\",\"confidence\",\"weather_p\",\"unsure\",\"description\"} "
      "or {\"file\",\"error\"}. Exits 2 only when nothing could be analysed");
  describe
      ->add_option("images", d->files,
                   "JPEG/PNG/BMP files, videos (.avi, .mp4, ...) or folders of frames "
                   "(index.csv time_s,file, else name order at --fps)")
      ->required();
  AddRecordingFlags(describe, &d->recording);
  describe->add_flag("--signals", d->signals, "Also print the raw measurements behind each answer");
  describe->add_flag("--no-pedestrians", d->no_pedestrians, "Skip the HOG people detector");

  auto b = std::make_shared<VisionBenchFlags>();
  CLI::App* bench = vision->add_subcommand(
      "bench", "Measure the cost per frame (decode + analysis) on images resized to WxH");
  bench->add_option("inputs", b->inputs, "Images, or directories of .jpg/.png")->required();
  bench->add_option("--width", b->width, "Frame width")
      ->check(CLI::Range(32, 8000))
      ->capture_default_str();
  bench->add_option("--height", b->height, "Frame height")
      ->check(CLI::Range(32, 8000))
      ->capture_default_str();
  bench->add_option("--rounds", b->rounds, "Passes over the images")
      ->check(CLI::Range(1, 1000))
      ->capture_default_str();
  bench->add_flag("--no-pedestrians", b->no_pedestrians, "Skip the HOG people detector");

  auto e = std::make_shared<VisionEvalFlags>();
  CLI::App* eval = vision->add_subcommand(
      "eval",
      "Score the analyser on rendered frames (NNNN.jpg + NNNN.json), labelled photos or "
      "recorded drives: accuracy tables, the weather probabilities' reliability (bins, ECE), "
      "the plan after each frame (dangerous misses: rain or fog planned as a dry, clear road; "
      "clear photos that keep the clear plan), the coverage curve and results by source. "
      "Labels other than " +
          JoinWeatherWords("/", "/") + " (night, say) are counted as unscored");
  eval->add_option("--rendered", e->rendered,
                   "Directory written by `scadas sim render` (repeatable)");
  eval->add_option("--labels", e->labels,
                   "Labels CSV (file,weather,road_type,...,note), files relative to it; "
                   "repeatable, results by source (the CSV's folder)");
  eval->add_option("--recording", e->recordings,
                   "A video or a folder of frames, every frame scored (repeatable)");
  eval->add_option("--truth", e->truth,
                   "The weather of every --recording frame (" + JoinWeatherWords(", ", " or ") +
                       ") unless the folder's index.csv has a weather column; without it they "
                       "are unscored");
  eval->add_option("--per-image", e->per_image,
                   "Also write one CSV row a frame here (file, truth, answer, p_" +
                       JoinWeatherWords("/", "/") +
                       ", "
                       "confidence, novelty, unsure, the plan, dangerous_miss...); --json has them "
                       "as \"images\"");
  AddRecordingFlags(eval, &e->recording);
  eval->add_option("--split", e->split, "Split CSV (file,part) over the labels' photos");
  eval->add_option("--part", e->part, "Score only this part of --split (e.g. heldout)");
  eval->add_flag("--no-flagged", e->no_flagged,
                 "Leave out frames whose CSV note doubts the weather label");

  auto t = std::make_shared<TrainCli>();
  CLI::App* train = AddVisionTrain(vision, t);

  *run = [&g, d, b, e, t, describe, bench, eval, train] {
    if (describe->parsed()) return RunDescribe(g, *d);
    if (train->parsed()) return RunVisionTrain(g, *t);
    if (eval->parsed()) return RunVisionEval(g, *e);
    if (bench->parsed()) return RunVisionBench(g, *b);
    return Fail("vision: give a subcommand: describe, eval, bench or train");
  };
}

}  // namespace scadas::cli
