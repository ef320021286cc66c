// The weather classifier: calibrated probabilities, rain read without
// streaks, and "unsure" on pictures unlike any road it was fitted on.
#include "scadas/vision/weather_model.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <numeric>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <random>

#include "scadas/core/realdata.hpp"
#include "scadas/core/road_conditions.hpp"
#include "scadas/sim/camera_renderer.hpp"
#include "scadas/vision/local_scene_analyzer.hpp"
#include "scadas/vision/vision_eval.hpp"
#include "scadas/vision/weather_train.hpp"

namespace scadas::vision {
namespace {

namespace fs = std::filesystem;

std::string Rendered(const char* scenario, Weather w, int index) {
  Result<SyntheticFrame> sf = SyntheticScenarioFrame(scenario, w, false, index);
  EXPECT_TRUE(sf.ok());
  Result<RenderedFrame> f = RenderCameraFrame(sf->view);
  EXPECT_TRUE(f.ok());
  return f->jpeg;
}

std::string Encode(const cv::Mat& img) {
  std::vector<uchar> buf;
  EXPECT_TRUE(cv::imencode(".jpg", img, buf));
  return {buf.begin(), buf.end()};
}

double Top(const WeatherProbabilities& p) { return *std::max_element(p.p.begin(), p.p.end()); }

TEST(WeatherModel, TheCommittedModelIsCompiledIn) {
  const WeatherModel& m = DefaultWeatherModel();
  EXPECT_EQ(m.features, WeatherFeatureNames());
  EXPECT_TRUE(m.provenance.contains("command")) << m.provenance.dump();
  EXPECT_GT(m.temperature, 0);
}

TEST(WeatherModel, ProbabilitiesSumToOneAndTheConfidenceIsTheCallsProbability) {
  SceneSignals s;
  for (Weather w : {Weather::kClear, Weather::kRain, Weather::kFog}) {
    Result<SceneAnalysis> a = AnalyzeFrame(Rendered("highway", w, 1003), {}, &s);
    ASSERT_TRUE(a.ok());
    const WeatherProbabilities& p = a->weather_p;
    EXPECT_NEAR(std::accumulate(p.p.begin(), p.p.end(), 0.0), 1, 1e-9);
    EXPECT_EQ(a->facts.weather, w) << ToString(w);
    EXPECT_FALSE(a->unsure);
    EXPECT_NEAR(a->confidence, p.Of(a->facts.weather), 0.006);  // rounded to 0.01
    EXPECT_DOUBLE_EQ(Top(p), p.Of(a->facts.weather));
  }
}

// The renderer leaves the streaks out of a good share of its rain frames;
// those must still read as rain (wet road, spray, drops, flat grey sky).
TEST(WeatherModel, RainWithoutStreaksIsStillRain) {
  const std::vector<std::string>& names = WeatherFeatureNames();
  const size_t streaks = std::find(names.begin(), names.end(), "streaks") - names.begin();
  ASSERT_LT(streaks, names.size());
  int without = 0, read_rain = 0;
  SceneSignals s;
  for (const char* scenario : {"highway", "downtown"}) {
    for (int i = 1000; i < 1030; ++i) {
      Result<SceneAnalysis> a = AnalyzeFrame(Rendered(scenario, Weather::kRain, i), {}, &s);
      ASSERT_TRUE(a.ok());
      if (WeatherFeatures(s)[streaks] > 0.15) continue;  // "streaks": this frame has them
      ++without;
      read_rain += a->facts.weather == Weather::kRain;
    }
  }
  ASSERT_GE(without, 10);
  EXPECT_GE(read_rain, without * 9 / 10) << read_rain << " of " << without;
}

// Just after a wiper sweep the glass is clear: rain frames as sharp as a
// clear day's must still read as rain (the wet road, spray, a grey sky),
// not on blur alone.
TEST(WeatherModel, SharpRainFramesAreStillRain) {
  const std::vector<std::string>& names = WeatherFeatureNames();
  const size_t detail = std::find(names.begin(), names.end(), "fine_detail") - names.begin();
  ASSERT_LT(detail, names.size());
  SceneSignals s;
  int sharp_rain = 0, read_rain = 0;
  for (const char* scenario : {"highway", "downtown"}) {
    // "Sharp": at least as much fine detail as three quarters of the same
    // road's clear frames.
    std::vector<double> clear_detail;
    for (int i = 1000; i < 1020; ++i) {
      ASSERT_TRUE(AnalyzeFrame(Rendered(scenario, Weather::kClear, i), {}, &s).ok());
      clear_detail.push_back(WeatherFeatures(s)[detail]);
    }
    std::sort(clear_detail.begin(), clear_detail.end());
    const double sharp = clear_detail[clear_detail.size() / 4];
    for (int i = 1000; i < 1060; ++i) {
      Result<SceneAnalysis> a = AnalyzeFrame(Rendered(scenario, Weather::kRain, i), {}, &s);
      ASSERT_TRUE(a.ok());
      if (WeatherFeatures(s)[detail] < sharp) continue;
      ++sharp_rain;
      read_rain += a->facts.weather == Weather::kRain;
    }
  }
  ASSERT_GE(sharp_rain, 10) << "the renderer should draw rain just after a wiper sweep";
  EXPECT_GE(read_rain, sharp_rain * 9 / 10) << read_rain << " of " << sharp_rain;
}

// Fog under sodium street lamps or a dusk sky is orange, not grey: the
// colour cues are read after a white balance, so a tinted fog is still fog.
TEST(WeatherModel, OrangeFogIsStillFog) {
  int frames = 0, read_fog = 0;
  for (const char* scenario : {"highway", "downtown"}) {
    for (int i = 1040; i < 1050; ++i) {
      const std::string jpeg = Rendered(scenario, Weather::kFog, i);
      cv::Mat img = cv::imdecode(std::vector<uchar>(jpeg.begin(), jpeg.end()), cv::IMREAD_COLOR);
      ASSERT_FALSE(img.empty());
      cv::multiply(img, cv::Scalar(0.35, 0.75, 1.15), img);  // B, G, R: sodium orange
      Result<SceneAnalysis> a = MakeLocalSceneAnalyzer()->Analyze(Encode(img));
      ASSERT_TRUE(a.ok());
      ++frames;
      read_fog += a->facts.weather == Weather::kFog;
    }
  }
  EXPECT_GE(read_fog, frames * 9 / 10) << read_fog << " of " << frames;
}

// Night fog glows (lamps and headlights lit in the droplets, halos round
// every light): rendered night fog reads as fog.
TEST(WeatherModel, LitNightFogReadsAsFog) {
  int frames = 0, read_fog = 0;
  SceneSignals s;
  for (const char* scenario : {"highway", "downtown"}) {
    for (int i = 1040; i < 1050; ++i) {
      Result<SyntheticFrame> sf = SyntheticScenarioFrame(scenario, Weather::kFog, true, i);
      ASSERT_TRUE(sf.ok());
      Result<RenderedFrame> f = RenderCameraFrame(sf->view);
      ASSERT_TRUE(f.ok());
      Result<SceneAnalysis> a = AnalyzeFrame(f->jpeg, {}, &s);
      ASSERT_TRUE(a.ok());
      ++frames;
      read_fog += a->facts.weather == Weather::kFog;
    }
  }
  EXPECT_GE(read_fog, frames * 8 / 10) << read_fog << " of " << frames;
}

TEST(WeatherModel, APictureUnlikeAnyRoadIsUnsure) {
  // A saturated colour chart and coloured noise: no road, no sky.
  cv::Mat chart(360, 640, CV_8UC3);
  for (int y = 0; y < chart.rows; ++y) {
    for (int x = 0; x < chart.cols; ++x) {
      const bool odd = ((x / 40) + (y / 40)) % 2;
      chart.at<cv::Vec3b>(y, x) = odd ? cv::Vec3b(255, 0, 255) : cv::Vec3b(0, 255, 0);
    }
  }
  cv::Mat noise(360, 640, CV_8UC3);
  cv::theRNG().state = 7;
  cv::randu(noise, cv::Scalar::all(0), cv::Scalar::all(256));
  auto analyzer = MakeLocalSceneAnalyzer();
  for (const cv::Mat* img : {&chart, &noise}) {
    Result<SceneAnalysis> a = analyzer->Analyze(Encode(*img));
    ASSERT_TRUE(a.ok());
    EXPECT_TRUE(a->unsure);
    EXPECT_EQ(a->facts.weather, Weather::kUnknown);
    EXPECT_LT(Top(a->weather_p), 0.5);
    EXPECT_LT(a->confidence, 0.3);
  }
}

// Held-out rendered frames (the model trains on indexes 2000+): the top
// probability means what it says, and no wrong call is confident.
TEST(WeatherModel, HeldOutRenderedFramesAreCalibrated) {
  std::vector<LabelledFrame> frames;
  for (const char* scenario : {"highway", "downtown"}) {
    for (Weather w : {Weather::kClear, Weather::kRain, Weather::kFog}) {
      for (int i = 1040; i < 1060; ++i) {
        LabelledFrame lf;
        lf.file = std::string(scenario) + std::to_string(i);
        lf.bytes = Rendered(scenario, w, i);
        lf.weather = w;
        frames.push_back(std::move(lf));
      }
    }
  }
  auto analyzer = MakeLocalSceneAnalyzer();
  const VisionEval ev = EvaluateFrames(frames, *analyzer);
  EXPECT_EQ(ev.calibration.frames, 120);
  // 0.046 before the street photos joined the training set, 0.082 since:
  // under-confidence on easy rendered frames (the temperature is floored at
  // 1 so that real photos are not over-trusted), not over-confidence, which
  // the next line guards.
  EXPECT_LT(ev.calibration.ece, 0.09) << ev.calibration.Markdown();
  EXPECT_EQ(ev.calibration.confident_wrong, 0) << ev.calibration.Markdown();
}

TEST(WeatherModel, RealDevPhotosGetNoConfidentWrongWeather) {
  std::optional<fs::path> real = RealDataDir();
  if (!real) GTEST_SKIP() << kNoRealData;
  const fs::path csv = *real / "images" / "LABELS.csv";
  if (!fs::exists(csv)) GTEST_SKIP() << "no " << csv << " here";
  Result<std::vector<LabelledFrame>> frames = ReadLabelsCsv(csv.string());
  ASSERT_TRUE(frames.ok());
  auto analyzer = MakeLocalSceneAnalyzer();
  const VisionEval ev = EvaluateFrames(*frames, *analyzer, true);
  EXPECT_EQ(ev.calibration.frames, 30);
  EXPECT_EQ(ev.calibration.confident_wrong, 0) << ev.calibration.Markdown();
}

TEST(WeatherModel, TrainingSeparatesClassesAndTheModelRoundTrips) {
  std::mt19937 rng(3);
  std::normal_distribution<double> noise(0, 0.3);
  const size_t n = WeatherFeatureNames().size();
  auto make = [&](int count) {
    std::vector<WeatherSample> out;
    for (int i = 0; i < count; ++i) {
      WeatherSample s;
      s.label = i % WeatherCount();
      s.x.resize(n);
      for (size_t j = 0; j < n; ++j) s.x[j] = noise(rng) + (static_cast<int>(j) % 3 == s.label);
      out.push_back(s);
    }
    return out;
  };
  const std::vector<WeatherSample> train = make(300), held = make(150);
  Result<WeatherModel> m = TrainWeatherModel(train, held);
  ASSERT_TRUE(m.ok()) << m.status().ToString();
  int hit = 0;
  for (const WeatherSample& s : held) {
    auto p = RawProbabilities(*m, s.x, m->temperature);
    hit += std::max_element(p.begin(), p.end()) - p.begin() == s.label;
  }
  EXPECT_GE(hit, 140);
  Result<WeatherModel> back = WeatherModel::FromJson(m->ToJson());
  ASSERT_TRUE(back.ok()) << back.status().ToString();
  EXPECT_EQ(RawProbabilities(*back, held[0].x, 1), RawProbabilities(*m, held[0].x, 1));
  EXPECT_FALSE(WeatherModel::FromJson(nlohmann::json{{"features", {"x"}}}).ok());
}

// How a weather is added (vision train --keep): the kept classes, their
// standardisation, temperature and novelty stay exactly as they were; only
// the missing class is fitted.
TEST(WeatherModel, AddingAWeatherKeepsTheOthersExactlyAsTheyWere) {
  std::mt19937 rng(5);
  std::normal_distribution<double> noise(0, 0.3);
  const size_t n = WeatherFeatureNames().size();
  std::vector<WeatherSample> train;
  for (int i = 0; i < 400; ++i) {
    WeatherSample s;
    s.label = i % WeatherCount();
    s.x.resize(n);
    for (size_t j = 0; j < n; ++j) s.x[j] = noise(rng) + (static_cast<int>(j) == s.label);
    train.push_back(s);
  }
  Result<WeatherModel> full = TrainWeatherModel(train, {});
  ASSERT_TRUE(full.ok()) << full.status().ToString();
  // The model as it was before the last row of the table existed.
  nlohmann::json before = full->ToJson();
  before["classes"].erase(before["classes"].size() - 1);
  before["temperature"] = 1.7;
  EXPECT_FALSE(WeatherModel::FromJson(before).ok());  // a shipped model must have every row
  Result<WeatherModel> base = WeatherModel::FromJson(before, /*partial=*/true);
  ASSERT_TRUE(base.ok()) << base.status().ToString();
  TrainOptions keep;
  keep.keep = &*base;
  Result<WeatherModel> added = TrainWeatherModel(train, {}, keep);
  ASSERT_TRUE(added.ok()) << added.status().ToString();
  const int last = WeatherCount() - 1;
  for (int k = 0; k < last; ++k) {
    EXPECT_EQ(added->weights[k], base->weights[k]) << k;
    EXPECT_EQ(added->bias[k], base->bias[k]) << k;
    EXPECT_EQ(added->class_mean[k], base->class_mean[k]) << k;
  }
  EXPECT_EQ(added->mean, base->mean);
  EXPECT_EQ(added->temperature, 1.7);
  EXPECT_EQ(added->max_novelty, base->max_novelty);
  EXPECT_FALSE(added->weights[last].empty());
  // The new class is learned: its own samples are mostly called it.
  int hit = 0, of = 0;
  for (const WeatherSample& s : train) {
    if (s.label != last) continue;
    auto p = RawProbabilities(*added, s.x, added->temperature);
    hit += std::max_element(p.begin(), p.end()) - p.begin() == last;
    ++of;
  }
  EXPECT_GE(hit, of * 8 / 10);
}

// Snow as another camera would show it (jittered colour, exposure, blur,
// crop, JPEG): never read clear. The bar is snow or unsure; measured
// 2026-12-25: 29 of 40, the other 11 rain (a slippery plan either way).
// The count may only go up.
TEST(WeatherModel, SnowThroughAnotherCameraIsNeverReadClear) {
  int snow_or_unsure = 0, clear = 0, frames = 0;
  for (int i = 1000; i < 1020; ++i) {
    for (const char* scenario : {"highway", "downtown"}) {
      Result<std::string> j = JitterFrame(Rendered(scenario, Weather::kSnow, i), 77 + i);
      ASSERT_TRUE(j.ok());
      SceneSignals sig;
      Result<SceneAnalysis> a = AnalyzeFrame(*j, {}, &sig);
      ASSERT_TRUE(a.ok());
      ++frames;
      clear += a->facts.weather == Weather::kClear;
      snow_or_unsure += a->facts.weather == Weather::kSnow || a->unsure;
    }
  }
  std::printf("jittered snow: %d of %d snow or unsure, %d clear\n", snow_or_unsure, frames, clear);
  EXPECT_GE(snow_or_unsure, 29) << "of " << frames;
  EXPECT_EQ(clear, 0) << "of " << frames;
}

// DAWN's mist-013 (in its fog folder; its note: "looks like SNOW"): white
// slush on the road under falling snow. Never read or planned as clear.
TEST(WeatherModel, ARealSnowyRoadIsNeverReadClear) {
  std::optional<fs::path> real = RealDataDir();
  if (!real) GTEST_SKIP() << kNoRealData;
  const fs::path photo = *real / "images" / "fog" / "dawn_mist-013.jpg";
  if (!fs::exists(photo)) GTEST_SKIP() << "no " << photo << " here";
  std::ifstream in(photo, std::ios::binary);
  const std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  SceneSignals s;
  Result<SceneAnalysis> a = AnalyzeFrame(bytes, {}, &s);
  ASSERT_TRUE(a.ok());
  EXPECT_NE(a->facts.weather, Weather::kClear);
  EXPECT_LT(a->weather_p.Of(Weather::kClear), 0.15);
  EXPECT_GT(s.white_ground, 0.15);  // the white cover is seen
}

}  // namespace
}  // namespace scadas::vision
