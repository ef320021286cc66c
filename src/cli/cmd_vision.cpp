// scadas vision describe IMAGE... : SceneFacts and description per image.
// scadas vision bench IMAGE|DIR... : cost per frame (decode + analysis).
#include <algorithm>
#include <filesystem>
#include <iomanip>
#include <iostream>
#include <memory>
#include <nlohmann/json.hpp>

#include "cli_common.hpp"
#include "cmd_vision_train.hpp"
#include "scadas/core/file_bytes.hpp"
#include "scadas/vision/local_scene_analyzer.hpp"
#include "scadas/vision/vision_eval.hpp"

namespace scadas::cli {
namespace {

struct DescribeOptions {
  std::vector<std::string> files;
  bool signals = false;
  bool no_pedestrians = false;
};

struct EvalOptions {
  std::vector<std::string> rendered;
  std::string labels;
  std::string split, part;
  bool no_flagged = false;
};

struct BenchOptions {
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

int RunDescribe(const GlobalOptions& g, const DescribeOptions& o) {
  LocalSceneAnalyzerOptions options;
  options.detect_pedestrians = !o.no_pedestrians;
  int ok = 0;
  for (const std::string& file : o.files) {
    nlohmann::json line{{"file", file}};
    Result<std::string> bytes = ReadImageFile(file);
    SceneSignals signals;
    Result<SceneAnalysis> a = bytes.ok() ? AnalyzeFrame(*bytes, options, &signals)
                                         : Result<SceneAnalysis>(bytes.status());
    if (a.ok()) {
      ++ok;
      line["facts"] = a->facts;
      line["confidence"] = a->confidence;
      line["weather_p"] = {{"clear", a->weather_p.clear},
                           {"rain", a->weather_p.rain},
                           {"fog", a->weather_p.fog}};
      line["unsure"] = a->unsure;
      line["description"] = a->description;
      if (o.signals) line["signals"] = SignalsJson(signals);
    } else {
      line["error"] = a.status().message();
    }
    if (g.json) {
      std::cout << line.dump() << "\n";
    } else if (a.ok()) {
      std::cout << file << ": " << a->description << " (confidence " << std::fixed
                << std::setprecision(2) << a->confidence << "; clear " << a->weather_p.clear
                << ", rain " << a->weather_p.rain << ", fog " << a->weather_p.fog
                << (a->unsure ? "; unsure" : "") << ")\n";
      if (o.signals) std::cout << "  signals " << line["signals"].dump() << "\n";
    } else {
      std::cout << file << ": error: " << a.status().message() << "\n";
    }
  }
  std::cout.flush();
  if (ok == 0) {
    std::cerr << "scadas: error: none of the " << o.files.size() << " input(s) could be analysed\n";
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

int RunBench(const GlobalOptions& g, const BenchOptions& o) {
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

int RunEval(const GlobalOptions& g, const EvalOptions& o) {
  if (o.rendered.empty() && o.labels.empty()) {
    return Fail("vision eval: give --rendered DIR and/or --labels CSV");
  }
  if (o.split.empty() != o.part.empty()) return Fail("vision eval: give --split and --part together");
  std::vector<LabelledFrame> frames;
  for (const std::string& dir : o.rendered) {
    Result<std::vector<LabelledFrame>> r = ReadRenderedFrames(dir);
    if (!r.ok()) return Fail(r.status().message());
    frames.insert(frames.end(), r->begin(), r->end());
  }
  if (!o.labels.empty()) {
    Result<std::vector<LabelledFrame>> r = ReadLabelsCsv(o.labels);
    if (!r.ok()) return Fail(r.status().message());
    if (!o.split.empty()) {
      r = SelectSplitPart(*r, o.split, o.part);
      if (!r.ok()) return Fail(r.status().message());
    }
    frames.insert(frames.end(), r->begin(), r->end());
  }
  std::unique_ptr<SceneAnalyzer> analyzer = MakeLocalSceneAnalyzer();
  VisionEval ev = EvaluateFrames(frames, *analyzer, !o.no_flagged);
  if (g.json) {
    std::cout << ev.ToJson().dump() << "\n";
  } else {
    std::cout << ev.Markdown();
  }
  return kExitOk;
}

}  // namespace

void RegisterVision(CLI::App& app, const GlobalOptions& g, Runner* run) {
  CLI::App* vision = app.add_subcommand("vision", "Describe road photos as SceneFacts");
  vision->require_subcommand(1);

  auto d = std::make_shared<DescribeOptions>();
  CLI::App* describe = vision->add_subcommand(
      "describe",
      "Print SceneFacts, confidence and description per image; with --json one line each, "
      "{\"file\",\"facts\",\"confidence\",\"description\"} or {\"file\",\"error\"}. Exits 2 only "
      "when no image could be analysed");
  describe->add_option("images", d->files, "JPEG/PNG/BMP files")->required();
  describe->add_flag("--signals", d->signals, "Also print the raw measurements behind each answer");
  describe->add_flag("--no-pedestrians", d->no_pedestrians, "Skip the HOG people detector");

  auto b = std::make_shared<BenchOptions>();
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

  auto e = std::make_shared<EvalOptions>();
  CLI::App* eval = vision->add_subcommand(
      "eval",
      "Score the analyser on rendered frames (NNNN.jpg + NNNN.json) or labelled photos: "
      "accuracy tables, and the weather probabilities' reliability (bins, ECE)");
  eval->add_option("--rendered", e->rendered,
                   "Directory written by `scadas sim render` (repeatable)");
  eval->add_option("--labels", e->labels, "Labels CSV (file,weather,road_type,...,note)");
  eval->add_option("--split", e->split, "Split CSV (file,part) over the labels' photos");
  eval->add_option("--part", e->part, "Score only this part of --split (e.g. heldout)");
  eval->add_flag("--no-flagged", e->no_flagged,
                 "Leave out frames whose CSV note doubts the weather label");

  auto t = std::make_shared<TrainCli>();
  CLI::App* train = AddVisionTrain(vision, t);

  *run = [&g, d, b, e, t, describe, bench, eval, train] {
    if (describe->parsed()) return RunDescribe(g, *d);
    if (train->parsed()) return RunVisionTrain(g, *t);
    if (eval->parsed()) return RunEval(g, *e);
    if (bench->parsed()) return RunBench(g, *b);
    return Fail("vision: give a subcommand: describe, eval, bench or train");
  };
}

}  // namespace scadas::cli
