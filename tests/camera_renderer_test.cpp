// The camera renderer draws what its ground truth says, with physical fog.
#include "scadas/sim/camera_renderer.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

namespace scadas {
namespace {

cv::Mat Decode(const std::string& jpeg) {
  std::vector<uchar> buf(jpeg.begin(), jpeg.end());
  return cv::imdecode(buf, cv::IMREAD_COLOR);
}

// Mean colour of a small patch of the ground `d` metres ahead on the
// camera axis (the middle of the ego lane, between the lane markings).
cv::Vec3d GroundAt(const cv::Mat& img, double d) {
  int y = static_cast<int>(HorizonRow(img.rows) + FocalPx(img.cols) * kCameraHeightM / d);
  cv::Scalar m = cv::mean(img(cv::Rect(img.cols / 2 - 3, y - 1, 6, 3)));
  return {m[0], m[1], m[2]};
}

double Gray(const cv::Mat& img) { return cv::mean(img)[0] + cv::mean(img)[1] + cv::mean(img)[2]; }

CameraView Highway(Weather w) {
  CameraView v;
  v.road_type = RoadType::kHighway;
  v.lanes = 3;
  v.ego_lane = 1;
  v.weather = w;
  return v;
}

TEST(CameraRenderer, Draws640x360JpegWithGroundTruth) {
  CameraView v = Highway(Weather::kClear);
  v.vehicles = {{20, 0}, {60, 3.6}, {300, 0}};
  Result<RenderedFrame> f = RenderCameraFrame(v);
  ASSERT_TRUE(f.ok()) << f.status().ToString();
  cv::Mat img = Decode(f->jpeg);
  EXPECT_EQ(img.cols, 640);
  EXPECT_EQ(img.rows, 360);
  EXPECT_EQ(f->facts.road_type, RoadType::kHighway);
  EXPECT_EQ(f->facts.weather, Weather::kClear);
  EXPECT_EQ(f->facts.light, Light::kDay);
  EXPECT_EQ(f->facts.lanes, 3);
  EXPECT_EQ(f->facts.vehicles_ahead, 2);  // the one at 300 m is beyond the truth range
  EXPECT_EQ(f->facts.traffic, Traffic::kModerate);
  EXPECT_NEAR(*f->facts.visibility_m, 1000, 0.1);
  EXPECT_EQ(f->truth["vehicles"].size(), 3u);
}

TEST(CameraRenderer, VisibilityIsKoschmiederOfBeta) {
  CameraView v = Highway(Weather::kFog);
  v.fog_beta = 3.912 / 80;
  v.vehicles = {{50, 0}, {120, 0}};
  Result<RenderedFrame> f = RenderCameraFrame(v);
  ASSERT_TRUE(f.ok());
  EXPECT_NEAR(*f->facts.visibility_m, 80, 0.1);
  EXPECT_NEAR(f->truth["fog_beta"].get<double>(), 3.912 / 80, 1e-9);
  EXPECT_EQ(f->facts.vehicles_ahead, 1);  // the one at 120 m is lost in the fog
}

TEST(CameraRenderer, FogPullsTheRoadTowardsTheAirlightWithDistance) {
  CameraView v = Highway(Weather::kFog);
  v.fog_beta = 3.912 / 60;
  cv::Mat fog = Decode(RenderCameraFrame(v)->jpeg);
  cv::Mat clear = Decode(RenderCameraFrame(Highway(Weather::kClear))->jpeg);
  const cv::Vec3d airlight(200, 200, 200);
  double near_gap = cv::norm(GroundAt(fog, 4) - airlight);
  double mid_gap = cv::norm(GroundAt(fog, 30) - airlight);
  double far_gap = cv::norm(GroundAt(fog, 90) - airlight);
  EXPECT_GT(near_gap, mid_gap + 10);
  EXPECT_GT(mid_gap, far_gap + 10);
  EXPECT_LT(far_gap, 25);  // beyond the visibility the road is nearly airlight
  // Transmission is exp(-beta d): at 30 m about 14 % of the road's own colour is left.
  double t30 = std::exp(-3.912 / 60 * 30);
  cv::Vec3d road_clear = GroundAt(clear, 4);  // clear, near: almost unattenuated asphalt
  cv::Vec3d expect = road_clear * 0.85 * t30 + airlight * (1 - t30);  // 0.85: overcast
  EXPECT_LT(cv::norm(GroundAt(fog, 30) - expect), 15);
  // The clear road (1000 m visibility) changes far less over the same distances.
  EXPECT_LT(cv::norm(GroundAt(clear, 4) - GroundAt(clear, 30)),
            0.3 * cv::norm(GroundAt(fog, 4) - GroundAt(fog, 30)));
}

TEST(CameraRenderer, DenserFogLowersContrast) {
  auto contrast = [](double vis) {
    CameraView v = Highway(Weather::kFog);
    v.fog_beta = 3.912 / vis;
    v.vehicles = {{15, 0}, {40, 3.6}};
    cv::Mat g;
    cv::cvtColor(Decode(RenderCameraFrame(v)->jpeg), g, cv::COLOR_BGR2GRAY);
    cv::Scalar mean, sd;
    cv::meanStdDev(g, mean, sd);
    return sd[0];
  };
  EXPECT_GT(contrast(150), contrast(60));
  EXPECT_GT(contrast(60), contrast(25));
}

TEST(CameraRenderer, NearVehicleStandsOutFarOneFades) {
  CameraView v = Highway(Weather::kFog);
  v.fog_beta = 3.912 / 60;
  v.vehicles = {{12, 0}};
  cv::Mat near_img = Decode(RenderCameraFrame(v)->jpeg);
  v.vehicles = {{70, 0}};
  cv::Mat far_img = Decode(RenderCameraFrame(v)->jpeg);
  cv::Mat empty = Decode(RenderCameraFrame(Highway(Weather::kFog))->jpeg);
  v.fog_beta = 3.912 / 60;
  EXPECT_GT(cv::norm(near_img, empty, cv::NORM_L1), 3 * cv::norm(far_img, empty, cv::NORM_L1));
}

TEST(CameraRenderer, RainDarkensTheRoadAndNightDarkensEverything) {
  cv::Mat clear = Decode(RenderCameraFrame(Highway(Weather::kClear))->jpeg);
  cv::Mat rain = Decode(RenderCameraFrame(Highway(Weather::kRain))->jpeg);
  CameraView n = Highway(Weather::kClear);
  n.night = true;
  Result<RenderedFrame> night = RenderCameraFrame(n);
  EXPECT_LT(cv::sum(GroundAt(rain, 8))[0], cv::sum(GroundAt(clear, 8))[0] - 30);
  EXPECT_LT(Gray(Decode(night->jpeg)), 0.6 * Gray(clear));
  EXPECT_EQ(night->facts.light, Light::kNight);
}

TEST(CameraRenderer, SameViewSameBytes) {
  CameraView v = Highway(Weather::kRain);
  v.vehicles = {{20, 0}};
  v.buildings = true;
  EXPECT_EQ(RenderCameraFrame(v)->jpeg, RenderCameraFrame(v)->jpeg);
  CameraView w = v;
  w.seed = 2;
  EXPECT_NE(RenderCameraFrame(v)->jpeg, RenderCameraFrame(w)->jpeg);
}

TEST(CameraRenderer, RejectsImpossibleViews) {
  CameraView v;
  v.lanes = 0;
  EXPECT_EQ(RenderCameraFrame(v).status().code(), Status::Code::kInvalidArgument);
  v.lanes = 2;
  v.ego_lane = 2;
  EXPECT_EQ(RenderCameraFrame(v).status().code(), Status::Code::kInvalidArgument);
}

TEST(SyntheticScenario, WalksTheLoopAndRevisitsPlaces) {
  Result<SyntheticFrame> a = SyntheticScenarioFrame("downtown", Weather::kUnknown, false, 3);
  Result<SyntheticFrame> b = SyntheticScenarioFrame("downtown", Weather::kUnknown, false, 27);
  Result<SyntheticFrame> c = SyntheticScenarioFrame("downtown", Weather::kUnknown, false, 10);
  ASSERT_TRUE(a.ok() && b.ok() && c.ok());
  EXPECT_EQ(a->ego.edge, b->ego.edge);
  EXPECT_EQ(a->ego.pos_m, b->ego.pos_m);
  EXPECT_NE(a->ego.edge, c->ego.edge);
  EXPECT_TRUE(a->view.buildings);
  EXPECT_FALSE(SyntheticScenarioFrame("moon", Weather::kClear, false, 0).ok());
}

TEST(SimRenderCli, WritesFramesAndGroundTruth) {
  std::filesystem::path dir =
      std::filesystem::temp_directory_path() / ("scadas_render_" + std::to_string(::getpid()));
  std::filesystem::remove_all(dir);
  std::string cmd = std::string(SCADAS_BINARY) + " sim render --scenario highway --weather fog " +
                    "--frames 3 --out " + dir.string() + " > /dev/null";
  ASSERT_EQ(std::system(cmd.c_str()), 0);
  for (const char* n : {"0000", "0001", "0002"}) {
    EXPECT_TRUE(std::filesystem::exists(dir / (std::string(n) + ".jpg")));
    std::ifstream js(dir / (std::string(n) + ".json"));
    nlohmann::json j = nlohmann::json::parse(js);
    EXPECT_EQ(j["facts"]["weather"], "fog");
    EXPECT_NEAR(j["visibility_m"].get<double>(), 3.912 / j["fog_beta"].get<double>(), 1e-6);
    EXPECT_EQ(j["ego"]["road_type"], "highway");
  }
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace scadas
