// Section 5 of the report: vision accuracy on rendered frames and photos.
#include "eval_context.hpp"
#include "scadas/realdata.hpp"
#include "scadas/local_scene_analyzer.hpp"
#include "scadas/vision_eval.hpp"

namespace scadas::eval {

void VisionAccuracy(Ctx& c) {
  c.md << "## 5. Vision accuracy\n\n### Rendered frames (section 1's frames)\n\n";
  std::unique_ptr<SceneAnalyzer> vision = MakeLocalSceneAnalyzer();
  VisionEval rendered = EvaluateFrames(c.rendered, *vision);
  c.md << rendered.Markdown() << "\n";
  {
    std::ofstream j = c.Csv("vision_rendered.json");
    j << rendered.ToJson().dump(2) << "\n";
  }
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
    }
  }
  c.progress->Step("vision: real photos");
}

}  // namespace scadas::eval
