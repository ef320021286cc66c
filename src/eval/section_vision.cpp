// Section 5 of the report: vision accuracy on rendered frames and photos.
#include <nlohmann/json.hpp>

#include "eval_context.hpp"
#include "scadas/agent/frame_plan.hpp"
#include "scadas/core/realdata.hpp"
#include "scadas/vision/local_scene_analyzer.hpp"
#include "scadas/vision/vision_eval.hpp"

namespace scadas::eval {
namespace {

// One reliability series for the plot: bin mean confidence, accuracy, frames.
void WriteReliability(Ctx& c, const std::string& name, const WeatherCalibration& cal) {
  std::ofstream dat = c.Csv(name);
  dat << "# mean_confidence accuracy frames (bins of 0.1 on the top weather probability)\n";
  for (const ReliabilityBin& b : cal.bins) {
    if (b.frames > 0) dat << b.mean_confidence << " " << b.accuracy << " " << b.frames << "\n";
  }
}

// The coverage curve's confidence sweep: coverage, accuracy, dangerous misses.
void WriteCoverage(Ctx& c, const std::string& name, const VisionEval& ev) {
  std::ofstream dat = c.Csv(name);
  dat << "# confidence_floor coverage accuracy dangerous_misses clear_plan_kept_share\n";
  for (const CoveragePoint& p : ev.coverage) {
    if (p.by != "confidence") continue;
    dat << p.threshold << " " << p.Coverage() << " " << p.Accuracy() << " " << p.dangerous_misses
        << " " << (p.clear_frames > 0 ? static_cast<double>(p.clear_kept) / p.clear_frames : 0)
        << "\n";
  }
}

}  // namespace

void VisionAccuracy(Ctx& c) {
  c.md << "## 5. Vision accuracy\n\n### Rendered frames (section 1's frames)\n\n";
  std::unique_ptr<SceneAnalyzer> vision = MakeLocalSceneAnalyzer();
  VisionEval rendered = EvaluateFrames(c.rendered, *vision);
  c.md << rendered.Markdown() << "\n";
  {
    std::ofstream j = c.Csv("vision_rendered.json");
    j << rendered.ToJson().dump(2) << "\n";
  }
  WriteReliability(c, "reliability_rendered.dat", rendered.calibration);
  bool real_series = false;
  c.progress->Step("vision: rendered frames");
  std::string real = c.o.realdata_dir;
  if (real.empty()) {
    std::optional<fs::path> dir = RealDataDir();
    real = dir ? (*dir / "images").string() : std::string("(") + kNoRealData + ")";
  }
  fs::path labels = fs::path(real) / "LABELS.csv";
  // The MWD street photos beside it (images-mwd/), when they are there.
  const fs::path mwd = fs::path(real).parent_path() / "images-mwd" / "LABELS.csv";
  c.md << "### Real photos (" << labels.string() << (fs::exists(mwd) ? ", " + mwd.string() : "")
       << ")\n\n";
  bool coverage_series = false;
  if (!fs::exists(labels)) {
    c.Note("no labelled photos at " + labels.string() + ": real-photo accuracy skipped.");
  } else if (c.o.quick) {
    c.Note("--quick: real-photo accuracy skipped.");
  } else {
    Result<std::vector<LabelledFrame>> frames = ReadLabelsCsv(labels.string());
    if (frames.ok() && fs::exists(mwd)) {
      Result<std::vector<LabelledFrame>> more = ReadLabelsCsv(mwd.string());
      if (!more.ok()) {
        frames = more.status();
      } else {
        frames->insert(frames->end(), more->begin(), more->end());
      }
    }
    if (!frames.ok()) {
      c.Note("labels: " + frames.status().message());
    } else {
      VisionEvalOptions options;
      options.include_flagged = false;
      options.plan = OneFramePlanner();
      options.plan_note = kOneFramePlanNote;
      VisionEval r = EvaluateFramesLocal(*frames, LocalSceneAnalyzerOptions{}, options);
      c.md << r.Markdown() << "\n";
      std::ofstream j = c.Csv("vision_real.json");
      j << r.ToJson().dump(2) << "\n";
      std::ofstream per_image = c.Csv("vision_real_images.csv");
      per_image << r.PerImageCsv();
      WriteReliability(c, "reliability_real.dat", r.calibration);
      WriteCoverage(c, "coverage_real.dat", r);
      real_series = r.calibration.frames > 0;
      coverage_series = !r.coverage.empty() && r.coverage.front().frames > 0;
    }
  }
  if (coverage_series) {
    c.md << "### Coverage curve on the real photos\n\n"
         << "Frames whose confidence is below a floor would be unsure (no weather evidence, so the "
            "belief keeps a wet road possible): as the floor rises, fewer frames are kept "
            "(coverage), those kept are more often right (accuracy), and fewer clear photos keep "
            "the clear plan. Floor 0 is the analyser as shipped.\n\n";
    c.PlotOrNote("vision_coverage",
                 "set title 'Real photos: accuracy and cost against coverage'\n"
                 "set xlabel 'coverage (share of frames not unsure)'\nset ylabel 'share'\n"
                 "set xrange [0:1.02]\nset yrange [0:1.05]\nset grid\nset key bottom left\n"
                 "plot 'coverage_real.dat' using 2:3 title 'accuracy of the kept frames' with "
                 "linespoints pt 7 lc rgb '#1f77b4', "
                 "'coverage_real.dat' using 2:5 title 'clear photos keeping the clear plan' with "
                 "linespoints pt 5 lc rgb '#2ca02c', "
                 "'coverage_real.dat' using 2:3:(sprintf('%.2f', $1)) notitle with labels "
                 "offset 0,1 font ',8'\n");
  }
  c.md << "### Reliability of the weather probabilities\n\n"
       << "Frames binned by their top weather probability: a calibrated analyser's points lie on "
          "the diagonal (of the frames it gives 0.8, 80 % are right). Point size: frames in the "
          "bin. The real photos include those the model was tuned on (data/vision/real_split.csv; "
          "`scadas vision eval --split ... --part heldout` scores the rest alone).\n\n";
  std::string plot =
      "set title 'Weather reliability diagram'\nset xlabel 'top weather probability'\n"
      "set ylabel 'share correct'\nset xrange [0.3:1]\nset yrange [0:1.05]\nset grid\n"
      "set key bottom right\n"
      "plot x title 'calibrated' with lines dt 2 lc rgb 'gray', "
      "'reliability_rendered.dat' using 1:2:(0.8 + sqrt($3)/3) title 'rendered' with points pt 7 "
      "ps variable lc rgb '#1f77b4'";
  if (real_series) {
    plot +=
        ", 'reliability_real.dat' using 1:2:(0.8 + sqrt($3)/3) title 'real photos' with points "
        "pt 5 ps variable lc rgb '#d62728'";
  }
  c.PlotOrNote("vision_reliability", plot + "\n");
  c.progress->Step("vision: real photos");
}

}  // namespace scadas::eval
