// The analyser's classification on its own: signals in, the call a driver
// hears out, no image. The signals are those ExtractFrameSignals measured on
// real frames (printed once, rounded to 6 digits; only the fields the
// classification reads), so each test is one frame's call.
#include "scene_classification.hpp"

#include <gtest/gtest.h>

#include "scadas/vision/weather_model.hpp"

namespace scadas::vision {
namespace {

// A frame's signals: the measurements, the ground rows behind the haze fit,
// the vehicles and lanes counted.
FrameSignals Frame(const SceneSignals& scene, int haze_rows, int vehicles, int lanes) {
  return {.scene = scene, .haze_rows = haze_rows, .vehicles = vehicles, .lanes = lanes};
}

// The frames' signals are a table, one frame a paragraph.
// clang-format off
// realdata/images/fog/dawn_mist-021.jpg: dense fog, vehicles fading out.
FrameSignals DenseFogPhoto() {
  return Frame({.mean_luma = 198.464, .top_luma = 216, .contrast = 0.100088,
                .dark_channel = 0.747916, .airlight = 0.890196, .saturation = 0.0333034,
                .edge_density = 0.00785686, .haze_beta = 0.17016, .streaks_slant = 0,
                .streaks_mirror = 0, .sky_saturation = 0.0304965, .blue_sky = 0,
                .road_vertical = 0.405653, .mirror_corr = 0.146199, .road_glare = 1,
                .fine_detail = 0.0790961, .sky_luma_std = 0.0404538, .light_halo = 0.729204,
                .fog_score = 4.53706, .rain_score = -4, .urban_score = -0.833457,
                .marking_lines = 1},
               70, 3, 1);
}

// realdata/images/clear/udacity_lanelines_solidYellowLeft.jpg: a sunny highway.
FrameSignals ClearHighwayPhoto() {
  return Frame({.mean_luma = 130.438, .top_luma = 151, .contrast = 0.135691,
                .dark_channel = 0.421613, .airlight = 0.705882, .saturation = 0.192324,
                .edge_density = 0.138785, .haze_beta = 0.00340489, .streaks_slant = 0.000351562,
                .streaks_mirror = 0.000247396, .sky_saturation = 0.204025, .blue_sky = 0.786108,
                .road_vertical = 0.358599, .mirror_corr = -0.140865, .road_glare = 0.219336,
                .fine_detail = 0.229594, .sky_luma_std = 0.12193, .light_halo = -0.347963,
                .fog_score = -1.84053, .rain_score = -3.93056, .urban_score = -7.85271,
                .marking_lines = 15},
               66, 3, 5);
}

// `scadas sim render --scenario highway --weather mixed --night`, frame 3:
// a dark frame under a black sky.
FrameSignals NightHighwayFrame() {
  return Frame({.mean_luma = 43.7479, .top_luma = 16, .contrast = 0.122321,
                .dark_channel = 0.127529, .airlight = 0.313725, .saturation = 0.356382,
                .edge_density = 0.0353646, .haze_beta = 0.0264429, .streaks_slant = 0,
                .streaks_mirror = 0, .sky_saturation = 0.554808, .blue_sky = 0,
                .road_vertical = 0.338665, .mirror_corr = -0.299977, .road_glare = 1,
                .fine_detail = 0.105489, .sky_luma_std = 0.0257851, .light_halo = 0.228505,
                .fog_score = -12.4481, .rain_score = -4, .urban_score = -3, .marking_lines = 4},
               28, 0, 3);
}

// The downtown night render, frame 0: lit windows and headlights brighten
// the frame above the "dark frame" bound, the sky above stays dark.
FrameSignals LitDowntownNightFrame() {
  return Frame({.mean_luma = 65.387, .top_luma = 52, .contrast = 0.140625,
                .dark_channel = 0.185593, .airlight = 0.396078, .saturation = 0.156689,
                .edge_density = 0.153194, .haze_beta = 0.0573385, .streaks_slant = 0.00159288,
                .streaks_mirror = 0.00204427, .sky_saturation = 0.231799, .blue_sky = 0,
                .road_vertical = 0.355764, .mirror_corr = 0.0337317, .road_glare = 0.960352,
                .fine_detail = 0.320212, .sky_luma_std = 0.141216, .light_halo = 0.207597,
                .fog_score = -4.01002, .rain_score = -3.69907, .urban_score = 4.19279,
                .marking_lines = 5},
               60, 4, 2);
}

// A uniform mid-gray frame (a covered or failed camera).
FrameSignals FeaturelessFrame() {
  return Frame({.mean_luma = 128, .top_luma = 128, .dark_channel = 0.501961, .airlight = 0.501961,
                .road_vertical = 0.5, .road_glare = 1, .featureless = true, .fog_score = 3.76225,
                .rain_score = -4, .urban_score = -3},
               0, 0, 0);
}

// clang-format on

TEST(SceneClassification, ShortHazeFitVisibilityIsFogAtThatDistance) {
  const SceneAnalysis a = ClassifyScene(DenseFogPhoto()).analysis;
  EXPECT_EQ(a.facts.weather, Weather::kFog);
  EXPECT_FALSE(a.unsure);
  EXPECT_GT(a.confidence, 0.9);
  EXPECT_EQ(a.facts.visibility_m, 23);  // 3.912 / beta, rounded
  EXPECT_EQ(a.facts.light, Light::kDay);
  EXPECT_EQ(a.facts.traffic, Traffic::kModerate);
  EXPECT_EQ(a.description, "highway, moderate traffic, fog, visibility about 20 m");
}

TEST(SceneClassification, FogWithoutAGroundProfileGetsATypicalFogDistance) {
  FrameSignals f = DenseFogPhoto();
  f.haze_rows = 0;  // no strip of road gave a fit
  const SceneAnalysis a = ClassifyScene(f).analysis;
  EXPECT_EQ(a.facts.weather, Weather::kFog);
  EXPECT_EQ(a.facts.visibility_m, 80);
}

TEST(SceneClassification, ClearDayReadsAtLeastAKilometre) {
  const SceneAnalysis a = ClassifyScene(ClearHighwayPhoto()).analysis;
  EXPECT_EQ(a.facts.weather, Weather::kClear);
  EXPECT_GT(a.confidence, 0.9);
  // In clear air the fit is a lower bound the camera cannot resolve: a clear
  // day never reads under 1000 m (this photo's fit says 1149 m).
  ASSERT_TRUE(a.facts.visibility_m.has_value());
  EXPECT_GE(*a.facts.visibility_m, 1000);
  FrameSignals hazier = ClearHighwayPhoto();
  hazier.scene.haze_beta = 3.912 / 756;
  EXPECT_EQ(ClassifyScene(hazier).analysis.facts.visibility_m, 1000);
  EXPECT_EQ(a.facts.road_type, RoadType::kHighway);
  EXPECT_EQ(a.facts.lanes, 5);
  EXPECT_EQ(a.facts.lane_markings, true);
  EXPECT_EQ(a.description, Describe(a.facts));
}

TEST(SceneClassification, DarkFrameIsNightWithVisibilityCappedAtHeadlightRange) {
  const SceneAnalysis a = ClassifyScene(NightHighwayFrame()).analysis;
  EXPECT_EQ(a.facts.light, Light::kNight);
  EXPECT_EQ(a.facts.visibility_m, 100);
  EXPECT_NE(a.description.find("at night"), std::string::npos) << a.description;
}

TEST(SceneClassification, DarkSkyMakesNightEvenWhenStreetLightsBrightenTheFrame) {
  FrameSignals f = LitDowntownNightFrame();
  EXPECT_EQ(ClassifyScene(f).analysis.facts.light, Light::kNight);
  EXPECT_EQ(ClassifyScene(f).analysis.facts.road_type, RoadType::kUrban);
  f.scene.top_luma = 120;  // the same frame under a daylit sky
  EXPECT_EQ(ClassifyScene(f).analysis.facts.light, Light::kDay);
}

TEST(SceneClassification, FeaturelessFrameIsUnsureAndSaysNothingOfTheRoad) {
  const SceneAnalysis a = ClassifyScene(FeaturelessFrame()).analysis;
  EXPECT_TRUE(a.unsure);
  EXPECT_EQ(a.facts.weather, Weather::kUnknown);
  EXPECT_LT(a.confidence, 0.3);
  EXPECT_EQ(a.facts.road_type, RoadType::kUnknown);
  EXPECT_FALSE(a.facts.visibility_m.has_value());
  EXPECT_FALSE(a.facts.vehicles_ahead.has_value());
  EXPECT_EQ(a.description, "road of unknown type");
}

TEST(SceneClassification, TruncatedFrameIsUnsureButKeepsTheFittedVisibility) {
  FrameSignals f = DenseFogPhoto();
  f.scene.truncated = true;
  const SceneAnalysis a = ClassifyScene(f).analysis;
  EXPECT_TRUE(a.unsure);
  EXPECT_EQ(a.facts.weather, Weather::kUnknown);
  EXPECT_LT(a.confidence, 0.3);
  EXPECT_EQ(a.facts.visibility_m, 23);  // no clear day's floor when unsure
}

TEST(SceneClassification, SignalsFarFromAnyTrainingFrameAreUnsure) {
  FrameSignals f = ClearHighwayPhoto();
  // Cues no road frame shows together: ten times the photo's fine detail, a
  // road that mirrors the sky exactly, a sky as mottled as a chessboard.
  f.scene.fine_detail = 2.5;
  f.scene.mirror_corr = 1;
  f.scene.sky_luma_std = 0.5;
  const SceneClassification c = ClassifyScene(f);
  EXPECT_GT(c.weather_novelty, DefaultWeatherModel().max_novelty) << c.weather_novelty;
  EXPECT_TRUE(c.analysis.unsure);
  EXPECT_EQ(c.analysis.facts.weather, Weather::kUnknown);
  EXPECT_LT(c.analysis.confidence, 0.3);
}

TEST(SceneClassification, TrafficClassFollowsTheVehiclesAhead) {
  FrameSignals f = ClearHighwayPhoto();
  const std::pair<int, Traffic> cases[] = {{0, Traffic::kLight},
                                           {1, Traffic::kLight},
                                           {2, Traffic::kModerate},
                                           {4, Traffic::kModerate},
                                           {5, Traffic::kHeavy}};
  for (const auto& [vehicles, traffic] : cases) {
    f.vehicles = vehicles;
    const SceneFacts facts = ClassifyScene(f).analysis.facts;
    EXPECT_EQ(facts.traffic, traffic) << vehicles << " vehicles";
    EXPECT_EQ(facts.vehicles_ahead, vehicles);
  }
}

}  // namespace
}  // namespace scadas::vision
