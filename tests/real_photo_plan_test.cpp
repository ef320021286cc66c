// Issue 25: on real photos, the belief after one frame never plans a dry,
// clear road where the photo shows rain or fog, and most clear photos still
// get the clear plan. The question the speed needs answered is "can I rule
// out a wet road and poor visibility?", asked of the whole chain: the
// analyser's probabilities, its clear-air evidence and the belief's
// worst plausible reading.
#include <gtest/gtest.h>

#include <filesystem>
#include <string>
#include <vector>

#include "scadas/agent/frame_plan.hpp"
#include "scadas/core/file_bytes.hpp"
#include "scadas/core/realdata.hpp"
#include "scadas/vision/local_scene_analyzer.hpp"
#include "scadas/vision/vision_eval.hpp"

namespace scadas {
namespace {

namespace fs = std::filesystem;

struct Planned {
  std::string file;
  Weather truth = Weather::kUnknown;
  FramePlan plan;  // as `scadas vision eval` plans it (agent/frame_plan.hpp)
};

std::vector<Planned> PlanEveryPhoto(const fs::path& real) {
  std::vector<Planned> out;
  auto analyzer = MakeLocalSceneAnalyzer();
  const FramePlanner plan = OneFramePlanner();
  for (const char* folder : {"images", "images-mwd"}) {
    const fs::path csv = real / folder / "LABELS.csv";
    if (!fs::exists(csv)) continue;
    Result<std::vector<LabelledFrame>> frames = ReadLabelsCsv(csv.string());
    EXPECT_TRUE(frames.ok()) << frames.status().ToString();
    if (!frames.ok()) continue;
    for (const LabelledFrame& lf : *frames) {
      Result<std::string> bytes = ReadFileBytes(lf.file);
      EXPECT_TRUE(bytes.ok()) << lf.file;
      if (!bytes.ok() || !lf.weather) continue;
      Result<SceneAnalysis> a = analyzer->Analyze(*bytes);
      EXPECT_TRUE(a.ok()) << lf.file;
      if (!a.ok()) continue;
      out.push_back({lf.file, *lf.weather, plan(*a)});
    }
  }
  return out;
}

TEST(RealPhotoPlan, NoRainOrFogPhotoIsPlannedAsADryClearRoadAndMostClearOnesAre) {
  std::optional<fs::path> real = RealDataDir();
  if (!real) GTEST_SKIP() << kNoRealData;
  const std::vector<Planned> planned = PlanEveryPhoto(*real);
  if (planned.empty()) GTEST_SKIP() << "no labelled photos under " << *real;
  int wet_photos = 0, clear_photos = 0, clear_kept = 0;
  for (const Planned& p : planned) {
    if (p.truth == Weather::kClear) {
      ++clear_photos;
      // The clear weather plan: two overcast street photos also read a short
      // sight line (buildings close ahead), which vision eval's stricter
      // "clear plan kept" counts against them (17 of 23 there).
      clear_kept += p.plan.weather == Weather::kClear;
    } else {
      ++wet_photos;
      EXPECT_FALSE(p.plan.dry_and_clear)
          << p.file << " (" << ToString(p.truth) << ") is planned as a dry, clear road";
    }
  }
  EXPECT_GT(wet_photos, 0);
  // The cost side: a clear photo with evidence of clear air keeps the clear plan.
  EXPECT_GE(clear_kept * 10, clear_photos * 8)
      << clear_kept << " of " << clear_photos << " clear photos kept the clear weather plan";
}

}  // namespace
}  // namespace scadas
