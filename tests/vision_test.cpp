// The local scene analyser: odd inputs never crash it, and it reads rendered
// frames and real photos as well as it did when these figures were measured.
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <sstream>

#include "scadas/core/realdata.hpp"
#include "scadas/core/road_conditions.hpp"
#include "scadas/sim/camera_renderer.hpp"
#include "scadas/vision/local_scene_analyzer.hpp"
#include "scadas/vision/vision_eval.hpp"

namespace scadas {
namespace {

namespace fs = std::filesystem;

std::string Encode(const cv::Mat& img, const char* ext = ".jpg") {
  std::vector<uchar> buf;
  EXPECT_TRUE(cv::imencode(ext, img, buf));
  return {buf.begin(), buf.end()};
}

cv::Mat Decode(const std::string& bytes) {
  std::vector<uchar> buf(bytes.begin(), bytes.end());
  return cv::imdecode(buf, cv::IMREAD_COLOR);
}

std::string Rendered(const std::string& scenario, Weather w, int index, bool night = false) {
  Result<SyntheticFrame> sf = SyntheticScenarioFrame(scenario, w, night, index);
  EXPECT_TRUE(sf.ok());
  Result<RenderedFrame> f = RenderCameraFrame(sf->view);
  EXPECT_TRUE(f.ok());
  return f->jpeg;
}

class VisionRobustness : public ::testing::Test {
 protected:
  std::unique_ptr<SceneAnalyzer> analyzer_ = MakeLocalSceneAnalyzer();
};

TEST_F(VisionRobustness, BlackFrameGivesALowConfidenceAnswer) {
  Result<SceneAnalysis> a =
      analyzer_->Analyze(Encode(cv::Mat(360, 640, CV_8UC3, cv::Scalar::all(0))));
  ASSERT_TRUE(a.ok()) << a.status().ToString();
  EXPECT_LT(a->confidence, 0.3);
  EXPECT_EQ(a->facts.weather, Weather::kUnknown);
  EXPECT_EQ(a->facts.light, Light::kNight);
  EXPECT_EQ(a->description, Describe(a->facts));
}

TEST_F(VisionRobustness, WhiteFrameGivesALowConfidenceAnswer) {
  Result<SceneAnalysis> a =
      analyzer_->Analyze(Encode(cv::Mat(360, 640, CV_8UC3, cv::Scalar::all(255))));
  ASSERT_TRUE(a.ok()) << a.status().ToString();
  EXPECT_LT(a->confidence, 0.3);
  EXPECT_EQ(a->facts.weather, Weather::kUnknown);
}

TEST_F(VisionRobustness, TinyFramesAreAClearError) {
  for (int side : {1, 3, 31}) {
    for (const char* ext : {".jpg", ".png"}) {
      Result<SceneAnalysis> a =
          analyzer_->Analyze(Encode(cv::Mat(side, side, CV_8UC3, cv::Scalar(90, 120, 200)), ext));
      ASSERT_FALSE(a.ok()) << side << ext;
      EXPECT_EQ(a.status().code(), Status::Code::kInvalidArgument);
      EXPECT_NE(a.status().message().find("pixels"), std::string::npos) << a.status().message();
    }
  }
}

TEST_F(VisionRobustness, HugeFrameIsReadLikeItsSmallVersion) {
  cv::Mat small = Decode(Rendered("highway", Weather::kFog, 3));
  cv::Mat huge;
  cv::resize(small, huge, cv::Size(8000, 6000), 0, 0, cv::INTER_LINEAR);
  Result<SceneAnalysis> a = analyzer_->Analyze(Encode(huge));
  ASSERT_TRUE(a.ok()) << a.status().ToString();
  EXPECT_EQ(a->facts.weather, Weather::kFog);
  EXPECT_EQ(a->facts.road_type, RoadType::kHighway);
}

TEST_F(VisionRobustness, JpegClaimingAGiganticSizeIsRefusedBeforeDecoding) {
  std::string jpeg = Rendered("highway", Weather::kClear, 0);
  // Patch the frame header (SOF0/SOF2) to claim 30000x30000 pixels.
  size_t sof = jpeg.find("\xff\xc0");
  if (sof == std::string::npos) sof = jpeg.find("\xff\xc2");
  ASSERT_NE(sof, std::string::npos);
  for (size_t off : {sof + 5, sof + 7}) {
    jpeg[off] = static_cast<char>(30000 >> 8);
    jpeg[off + 1] = static_cast<char>(30000 & 0xff);
  }
  Result<SceneAnalysis> a = analyzer_->Analyze(jpeg);
  ASSERT_FALSE(a.ok());
  EXPECT_NE(a.status().message().find("200 Mpx"), std::string::npos) << a.status().message();
}

TEST_F(VisionRobustness, GrayscaleFrameIsAnalysed) {
  cv::Mat gray;
  cv::cvtColor(Decode(Rendered("downtown", Weather::kFog, 5)), gray, cv::COLOR_BGR2GRAY);
  Result<SceneAnalysis> a = analyzer_->Analyze(Encode(gray));
  ASSERT_TRUE(a.ok()) << a.status().ToString();
  EXPECT_GE(a->confidence, 0.0);
  EXPECT_LE(a->confidence, 1.0);
  EXPECT_EQ(a->facts.weather, Weather::kFog);  // no colour, lots of airlight
}

TEST_F(VisionRobustness, TruncatedJpegIsAnErrorOrALowConfidenceAnswer) {
  const std::string full = Rendered("highway", Weather::kClear, 1);
  for (double keep : {0.9, 0.5, 0.1, 0.01}) {
    std::string cut = full.substr(0, static_cast<size_t>(keep * full.size()));
    Result<SceneAnalysis> a = analyzer_->Analyze(cut);
    if (a.ok()) {
      EXPECT_LE(a->confidence, 0.25) << keep;
    } else {
      EXPECT_EQ(a.status().code(), Status::Code::kInvalidArgument) << keep;
    }
  }
}

TEST_F(VisionRobustness, NonImagesAreAClearError) {
  for (const std::string& bytes :
       {std::string(), std::string("{\"utterance\": \"hello\"}\n"), std::string(5000, '\x7f'),
        std::string("\xff\xd8\xff\xe0 not really a jpeg"), std::string("\x89PNG\r\n\x1a\n", 8)}) {
    Result<SceneAnalysis> a = analyzer_->Analyze(bytes);
    ASSERT_FALSE(a.ok());
    EXPECT_EQ(a.status().code(), Status::Code::kInvalidArgument);
    EXPECT_FALSE(a.status().message().empty());
  }
}

TEST_F(VisionRobustness, StripLikeFramesAreRefused) {
  Result<SceneAnalysis> a =
      analyzer_->Analyze(Encode(cv::Mat(40, 2000, CV_8UC3, cv::Scalar(80, 80, 80))));
  ASSERT_FALSE(a.ok());
  EXPECT_NE(a.status().message().find("aspect"), std::string::npos);
}

TEST_F(VisionRobustness, PngAndJpegOfTheSameFrameAgree) {
  cv::Mat img = Decode(Rendered("downtown", Weather::kRain, 7));
  Result<SceneAnalysis> j = analyzer_->Analyze(Encode(img, ".jpg"));
  Result<SceneAnalysis> p = analyzer_->Analyze(Encode(img, ".png"));
  ASSERT_TRUE(j.ok() && p.ok());
  EXPECT_EQ(j->facts.weather, p->facts.weather);
  EXPECT_EQ(j->facts.road_type, p->facts.road_type);
}

TEST(VisionAnalyzer, SameFrameGivesTheSameWords) {
  auto analyzer = MakeLocalSceneAnalyzer();
  const std::string frame = Rendered("downtown", Weather::kFog, 11);
  Result<SceneAnalysis> a = analyzer->Analyze(frame);
  Result<SceneAnalysis> b = analyzer->Analyze(frame);
  ASSERT_TRUE(a.ok() && b.ok());
  EXPECT_EQ(a->facts, b->facts);
  EXPECT_EQ(a->description, b->description);
  EXPECT_EQ(a->description, Describe(a->facts));
}

TEST(VisionAnalyzer, RainLeaningTheOtherWayIsStillRain) {
  auto analyzer = MakeLocalSceneAnalyzer();
  for (int i = 0; i < 5; ++i) {
    cv::Mat mirrored;
    cv::flip(Decode(Rendered(i % 2 ? "downtown" : "highway", Weather::kRain, i)), mirrored, 1);
    Result<SceneAnalysis> a = analyzer->Analyze(Encode(mirrored));
    ASSERT_TRUE(a.ok());
    EXPECT_EQ(a->facts.weather, Weather::kRain) << i;
  }
}

TEST(VisionAnalyzer, SeesNightOnRenderedNightFrames) {
  auto analyzer = MakeLocalSceneAnalyzer();
  int night = 0;
  for (int i = 0; i < 10; ++i) {
    for (const char* scenario : {"highway", "downtown"}) {
      Result<SceneAnalysis> a = analyzer->Analyze(Rendered(scenario, Weather::kClear, i, true));
      ASSERT_TRUE(a.ok());
      night += a->facts.light == Light::kNight;
    }
  }
  EXPECT_GE(night, 18);  // measured 20/20 (58/60 over 60 frames)
}

// --- Accuracy on freshly rendered frames: 2 scenarios x every weather -----

// Every cell of scenario x the table's weathers.
VisionEval EvaluateRendered(int start, int per_cell) {
  std::vector<LabelledFrame> frames;
  for (const char* scenario : {"highway", "downtown"}) {
    for (const WeatherRow& row : WeatherTable()) {
      for (int i = start; i < start + per_cell; ++i) {
        Result<SyntheticFrame> sf = SyntheticScenarioFrame(scenario, row.weather, false, i);
        EXPECT_TRUE(sf.ok());
        Result<RenderedFrame> f = RenderCameraFrame(sf->view);
        EXPECT_TRUE(f.ok());
        LabelledFrame lf;
        lf.file = std::string(scenario) + "-" + std::string(row.word) + "-" + std::to_string(i);
        lf.bytes = f->jpeg;
        lf.group = std::string(scenario) + "-" + std::string(row.word);
        lf.weather = f->facts.weather;
        lf.road_type = f->facts.road_type;
        lf.light = f->facts.light;
        lf.traffic = f->facts.traffic;
        lf.visibility_m = VisibilityFromBeta(f->fog_beta);
        lf.lanes = f->facts.lanes;
        lf.vehicles_ahead = f->facts.vehicles_ahead;
        frames.push_back(std::move(lf));
      }
    }
  }
  auto analyzer = MakeLocalSceneAnalyzer();
  return EvaluateFrames(frames, *analyzer);
}

void ExpectIssueTargets(const VisionEval& ev) {
  EXPECT_EQ(ev.frames, 2 * 60 * WeatherCount());
  EXPECT_EQ(ev.errors, 0);
  EXPECT_GE(ev.weather.Accuracy(), 0.95) << ev.Markdown();
  EXPECT_GE(ev.road_type.Accuracy(), 0.95) << ev.Markdown();
  for (const auto& [group, c] : ev.weather_by_group) {
    EXPECT_GE(c.Accuracy(), 0.95) << group;
  }
  ASSERT_EQ(ev.fog_frames_with_truth, 120);
  EXPECT_GE(ev.fog_visibility_within_1_5, 114) << ev.Markdown();  // 95 % of the fog frames
  EXPECT_GT(ev.fog_visibility_ratio_median, 0.8);
  EXPECT_LT(ev.fog_visibility_ratio_median, 1.25);
}

// The frames `scadas sim render --frames 60` writes for each cell.
TEST(VisionAccuracy, RenderedMatrixMeetsTheIssueTargets) {
  ExpectIssueTargets(EvaluateRendered(0, 60));
}

// Frames the thresholds were not tuned on (other visits of the loop).
TEST(VisionAccuracy, RenderedMatrixHeldOutFramesMeetTheTargets) {
  ExpectIssueTargets(EvaluateRendered(1000, 60));
}

// --- Real photos ---------------------------------------------------------

fs::path RealData() { return RealDataDir().value_or(fs::path("/nonexistent-realdata")); }

// Figures measured when this test was written; they may only go up.
TEST(VisionAccuracy, RealPhotosDoNotGetWorse) {
  const fs::path csv = RealData() / "images" / "LABELS.csv";
  if (!fs::exists(csv)) GTEST_SKIP() << "no " << csv << " here";
  Result<std::vector<LabelledFrame>> frames = ReadLabelsCsv(csv.string());
  ASSERT_TRUE(frames.ok()) << frames.status().ToString();
  auto analyzer = MakeLocalSceneAnalyzer();
  VisionEval all = EvaluateFrames(*frames, *analyzer, true);
  VisionEval clean = EvaluateFrames(*frames, *analyzer, false);
  EXPECT_EQ(all.frames, 30);
  EXPECT_EQ(all.errors, 0);
  // 27 of 30 since the weather model: the one photo it lost, DAWN foggy-004,
  // is labelled fog but its own note says "looks like RAIN/wet road", and it
  // is now read as rain at 0.58 (the belief then assumes a wet road either
  // way). The 24 unflagged photos are all still right.
  EXPECT_GE(all.weather.correct, 27) << all.Markdown();      // of 30
  EXPECT_GE(clean.weather.correct, 24) << clean.Markdown();  // of 24 unflagged
  EXPECT_GE(all.road_type.correct, 18) << all.Markdown();    // of 24 with a road label
}

// --- Cost ------------------------------------------------------------------

TEST(VisionBench, ReportsFiguresForRenderedFrames) {
  // Not a timing assertion (that is `scadas vision bench`'s job): the bench
  // runs and its figures are consistent.
  std::vector<std::string> frames{Rendered("highway", Weather::kFog, 0),
                                  Rendered("downtown", Weather::kClear, 1)};
  Result<VisionBenchResult> r = BenchLocalAnalyzer(frames, 640, 360, 2);
  ASSERT_TRUE(r.ok()) << r.status().ToString();
  EXPECT_EQ(r->frames, 4);
  EXPECT_GT(r->median_ms, 0);
  EXPECT_LE(r->median_ms, r->max_ms);
  EXPECT_FALSE(BenchLocalAnalyzer({}, 640, 360, 1).ok());
}

// --- Command line --------------------------------------------------------

struct CliRun {
  int code;
  std::string out;
};

CliRun RunScadas(const std::string& args) {
  const fs::path out =
      fs::temp_directory_path() / ("scadas_vision_cli_" + std::to_string(getpid()));
  std::string cmd = std::string(SCADAS_BINARY) + " " + args + " > " + out.string() + " 2>/dev/null";
  int status = std::system(cmd.c_str());
  std::ifstream in(out);
  std::stringstream ss;
  ss << in.rdbuf();
  fs::remove(out);
  return {WEXITSTATUS(status), ss.str()};
}

class VisionCli : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() / ("scadas_vision_test_" + std::to_string(getpid()));
    fs::create_directories(dir_);
    std::ofstream(dir_ / "fog.jpg", std::ios::binary) << Rendered("highway", Weather::kFog, 2);
    std::ofstream(dir_ / "notes.txt") << "not an image\n";
  }
  void TearDown() override { fs::remove_all(dir_); }
  fs::path dir_;
};

TEST_F(VisionCli, DescribeJsonGivesOneLinePerImageAndErrorsPerFile) {
  CliRun r = RunScadas("vision describe --json " + (dir_ / "fog.jpg").string() + " " +
                       (dir_ / "notes.txt").string() + " " + (dir_ / "missing.jpg").string());
  EXPECT_EQ(r.code, 0);  // at least one image was analysed
  std::istringstream lines(r.out);
  std::vector<nlohmann::json> js;
  for (std::string l; std::getline(lines, l);) js.push_back(nlohmann::json::parse(l));
  ASSERT_EQ(js.size(), 3u) << r.out;
  EXPECT_EQ(js[0]["facts"]["weather"], "fog");
  EXPECT_EQ(js[0]["facts"]["road_type"], "highway");
  EXPECT_TRUE(js[0]["confidence"].is_number());
  EXPECT_TRUE(js[0]["description"].is_string());
  EXPECT_TRUE(js[0]["file"].is_string());
  EXPECT_TRUE(js[1]["error"].is_string());
  EXPECT_FALSE(js[1].contains("facts"));
  EXPECT_TRUE(js[2]["error"].is_string());
}

TEST_F(VisionCli, DescribeExitsTwoWhenNothingCouldBeAnalysed) {
  CliRun r = RunScadas("vision describe --json " + (dir_ / "notes.txt").string());
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.out.find("\"error\""), std::string::npos);
  EXPECT_EQ(RunScadas("vision describe --bogus-flag " + (dir_ / "fog.jpg").string()).code, 2);
  EXPECT_EQ(RunScadas("vision describe").code, 2);
}

TEST_F(VisionCli, ReplayAnalysesTheFrameWhenVisionIsNeeded) {
  std::ofstream(dir_ / "s.jsonl")
      << "{\"utterance\": \"Could you recommend a safe speed for this road?\", "
         "\"telemetry\": {\"speed_mph\": 60, \"speed_limit_mph\": 65, \"road_type\": \"highway\"}, "
         "\"frame\": \"fog.jpg\"}\n";
  CliRun r = RunScadas("replay --json " + (dir_ / "s.jsonl").string());
  ASSERT_EQ(r.code, 0) << r.out;
  nlohmann::json t = nlohmann::json::parse(r.out.substr(0, r.out.find('\n')));
  EXPECT_EQ(t["context"]["scene_source"], "vision") << t.dump();
  EXPECT_EQ(t["context"]["scene"]["weather"], "fog") << t.dump();
  EXPECT_TRUE(t["modules"].contains("vision")) << t.dump();
}

TEST_F(VisionCli, ChatWithAFrameAnswersFromTheCamera) {
  std::ofstream(dir_ / "chat.txt") << "what do you see\n";
  CliRun r = RunScadas("chat --no-sim --scenario highway --json --frame " +
                       (dir_ / "fog.jpg").string() + " < " + (dir_ / "chat.txt").string());
  ASSERT_EQ(r.code, 0) << r.out;
  nlohmann::json t = nlohmann::json::parse(r.out.substr(0, r.out.find('\n')));
  EXPECT_EQ(t["context"]["scene_source"], "vision") << t.dump();
  EXPECT_NE(t["response"].get<std::string>().find("fog"), std::string::npos) << t.dump();
  EXPECT_EQ(RunScadas("chat --no-sim --frame " + (dir_ / "missing.jpg").string() + " < " +
                      (dir_ / "chat.txt").string())
                .code,
            2);
}

}  // namespace
}  // namespace scadas
