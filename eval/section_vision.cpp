// Section 5 of the report: vision accuracy on rendered frames and photos.
#include "eval_context.hpp"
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
  c.md << "### Real photos (" << labels.string() << ")\n\n";
  if (!fs::exists(labels)) {
    c.Note("no labelled photos at " + labels.string() + ": real-photo accuracy skipped.");
  } else if (c.o.quick) {
    c.Note("--quick: real-photo accuracy skipped.");
  } else {
    Result<std::vector<LabelledFrame>> frames = ReadLabelsCsv(labels.string());
    if (!frames.ok()) {
      c.Note("labels: " + frames.status().message());
    } else {
      VisionEval r = EvaluateFrames(*frames, *vision, /*include_flagged=*/false);
      c.md << r.Markdown() << "\n";
      std::ofstream j = c.Csv("vision_real.json");
      j << r.ToJson().dump(2) << "\n";
      WriteReliability(c, "reliability_real.dat", r.calibration);
      real_series = r.calibration.frames > 0;
    }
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
    plot += ", 'reliability_real.dat' using 1:2:(0.8 + sqrt($3)/3) title 'real photos' with points "
            "pt 5 ps variable lc rgb '#d62728'";
  }
  c.PlotOrNote("vision_reliability", plot + "\n");
  c.progress->Step("vision: real photos");
}

}  // namespace scadas::eval
