// `scadas vision eval` on a user's own photos (issue 25 part 3): per-image
// results in JSON and CSV, labels it does not know counted as unscored, and
// the plan after each frame (the dangerous misses: a wet or foggy road
// planned as dry and clear).
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "scadas/agent/frame_plan.hpp"
#include "scadas/core/realdata.hpp"
#include "scadas/core/road_conditions.hpp"
#include "scadas/sim/camera_renderer.hpp"

namespace scadas {
namespace {

namespace fs = std::filesystem;

struct CliResult {
  int code;
  std::string out;
};

CliResult Scadas(const std::string& args, const std::string& cwd = "") {
  const fs::path out = fs::temp_directory_path() / ("scadas_veval_" + std::to_string(getpid()));
  std::string cmd = std::string(SCADAS_BINARY) + " " + args + " > " + out.string() + " 2>&1";
  if (!cwd.empty()) cmd = "cd '" + cwd + "' && " + cmd;
  const int status = std::system(cmd.c_str());
  std::ifstream in(out);
  std::stringstream ss;
  ss << in.rdbuf();
  fs::remove(out);
  return {WEXITSTATUS(status), ss.str()};
}

std::string Rendered(const std::string& scenario, Weather w, int index) {
  Result<SyntheticFrame> sf = SyntheticScenarioFrame(scenario, w, false, index);
  EXPECT_TRUE(sf.ok());
  Result<RenderedFrame> f = RenderCameraFrame(sf->view);
  EXPECT_TRUE(f.ok());
  return f->jpeg;
}

class VisionEvalCli : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() / ("scadas_vision_eval_" + std::to_string(getpid()));
    fs::remove_all(dir_);
    fs::create_directories(dir_ / "mine");
    std::ofstream(dir_ / "mine" / "a.jpg", std::ios::binary)
        << Rendered("highway", Weather::kClear, 3);
    std::ofstream(dir_ / "mine" / "b.jpg", std::ios::binary)
        << Rendered("highway", Weather::kFog, 4);
    std::ofstream(dir_ / "mine" / "c.jpg", std::ios::binary)
        << Rendered("downtown", Weather::kClear, 5);
    std::ofstream(dir_ / "mine" / "LABELS.csv") << "file,weather,note\n"
                                                   "a.jpg,clear,\n"
                                                   "b.jpg,fog,\n"
                                                   "c.jpg,sand,\"a sandstorm, \"\"sand\"\"\"\n";
  }
  void TearDown() override { fs::remove_all(dir_); }
  fs::path dir_;
};

TEST_F(VisionEvalCli, ASandRowIsUnscoredAndEveryImageIsWritten) {
  const fs::path csv = dir_ / "out.csv";
  CliResult r = Scadas("vision eval --json --labels " + (dir_ / "mine" / "LABELS.csv").string() +
                       " --per-image " + csv.string());
  ASSERT_EQ(r.code, 0) << r.out;
  nlohmann::json j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j["frames"], 3);
  EXPECT_EQ(j["weather"]["total"], 2);  // the sand row is not scored (no such weather)
  EXPECT_EQ(j["unscored"]["frames"], 1);
  EXPECT_EQ(j["unscored"]["labels"]["sand"], 1);
  ASSERT_EQ(j["images"].size(), 3u);
  const nlohmann::json& sand = j["images"][2];
  EXPECT_EQ(sand["truth"], "sand");
  EXPECT_FALSE(sand["scored"].get<bool>());
  EXPECT_EQ(sand["source"], "mine");
  for (const auto& img : j["images"]) {
    for (const char* k :
         {"file", "answer", "weather_p", "confidence", "novelty", "unsure", "plan"}) {
      EXPECT_TRUE(img.contains(k)) << k << " in " << img.dump();
    }
  }
  EXPECT_EQ(j["plan"]["wet_frames"], 1);
  EXPECT_EQ(j["plan"]["clear_frames"], 1);
  EXPECT_FALSE(j["coverage"].empty());

  std::ifstream in(csv);
  std::vector<std::string> rows;
  for (std::string l; std::getline(in, l);) rows.push_back(l);
  ASSERT_EQ(rows.size(), 4u);
  std::string header = "source,file,time_s,truth,scored,answer,";
  for (const std::string& w : WeatherWords()) header += "p_" + w + ",";  // one a weather
  EXPECT_EQ(rows[0].rfind(header + "confidence,novelty,unsure,plan_weather", 0), 0u) << rows[0];
  EXPECT_NE(rows[3].find(",sand,0,"), std::string::npos) << rows[3];

  CliResult text = Scadas("vision eval --labels " + (dir_ / "mine" / "LABELS.csv").string());
  ASSERT_EQ(text.code, 0) << text.out;
  EXPECT_NE(text.out.find("unscored: 1"), std::string::npos) << text.out;
  EXPECT_NE(text.out.find("c.jpg: sand"), std::string::npos) << text.out;
  EXPECT_NE(text.out.find("dangerous misses"), std::string::npos) << text.out;
}

TEST_F(VisionEvalCli, ABadLabelsFileIsStillAnError) {
  std::ofstream(dir_ / "bad.csv") << "name,label\na.jpg,clear\n";
  CliResult r = Scadas("vision eval --labels " + (dir_ / "bad.csv").string());
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.out.find("needs the columns file and weather"), std::string::npos) << r.out;
}

SceneAnalysis Reading(double clear, double rain, double fog, bool unsure = false) {
  SceneAnalysis a;
  a.weather_p.p.assign(WeatherCount(), 0);
  a.weather_p.p[WeatherIndex(Weather::kClear)] = clear;
  a.weather_p.p[WeatherIndex(Weather::kRain)] = rain;
  a.weather_p.p[WeatherIndex(Weather::kFog)] = fog;
  a.unsure = unsure;
  a.facts.weather = unsure                          ? Weather::kUnknown
                    : clear >= rain && clear >= fog ? Weather::kClear
                    : rain >= fog                   ? Weather::kRain
                                                    : Weather::kFog;
  a.confidence = std::max({clear, rain, fog});
  a.facts.visibility_m = 1000;
  a.facts.light = Light::kDay;
  return a;
}

// The plan a dangerous miss is judged by: only a frame that rules rain and
// fog out gets the dry, clear road.
TEST(FramePlan, OnlyAFrameThatRulesOutAWetRoadGetsTheDryPlan) {
  const FramePlan sure = PlanAfterOneFrame(Reading(0.96, 0.02, 0.02));
  EXPECT_TRUE(sure.dry_and_clear);
  EXPECT_EQ(sure.weather, Weather::kClear);
  EXPECT_DOUBLE_EQ(sure.speed_mph, 45);
  // Clear is the call, but rain keeps a real chance: the plan is wet.
  const FramePlan doubt = PlanAfterOneFrame(Reading(0.70, 0.25, 0.05));
  EXPECT_FALSE(doubt.dry_and_clear);
  EXPECT_LT(doubt.speed_mph, 45);
  // A picture it does not know is no evidence: a wet road stays possible.
  EXPECT_FALSE(PlanAfterOneFrame(Reading(0.9, 0.05, 0.05, /*unsure=*/true)).dry_and_clear);
  // Dry, but a visibility that lowers the speed is not a clear road.
  SceneAnalysis murky = Reading(0.96, 0.02, 0.02);
  murky.facts.visibility_m = 60;
  EXPECT_FALSE(PlanAfterOneFrame(murky).dry_and_clear);
}

// Both real folders at once, their paths relative: results by source.
TEST(VisionEvalRealData, BothFoldersGiveResultsBySource) {
  const std::optional<fs::path> real = RealDataDir();
  if (!real || !fs::exists(*real / "images-mwd" / "LABELS.csv")) GTEST_SKIP() << kNoRealData;
  const std::string base = real->filename().string();
  CliResult r = Scadas("vision eval --json --labels " + base + "/images/LABELS.csv --labels " +
                           base + "/images-mwd/LABELS.csv",
                       real->parent_path().string());
  ASSERT_EQ(r.code, 0) << r.out;
  nlohmann::json j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j["errors"], 0);
  ASSERT_TRUE(j["by_source"].contains("images")) << j["by_source"].dump();
  ASSERT_TRUE(j["by_source"].contains("images-mwd")) << j["by_source"].dump();
  EXPECT_EQ(j["by_source"]["images"]["frames"], 30);
  EXPECT_EQ(j["by_source"]["images-mwd"]["frames"], 29);
  EXPECT_EQ(j["plan"]["wet_frames"], 36);  // 20 DAWN fog + 16 MWD rain
  EXPECT_EQ(j["plan"]["clear_frames"], 23);
  EXPECT_EQ(j["plan"]["dangerous_miss_files"].size(), j["plan"]["dangerous_misses"].get<size_t>());
  int misses = 0;
  for (const auto& [name, s] : j["by_source"].items()) misses += s["dangerous_misses"].get<int>();
  EXPECT_EQ(misses, j["plan"]["dangerous_misses"].get<int>());
}

}  // namespace
}  // namespace scadas
