// The view signature and SceneMemory::RecallSameView on rendered camera
// frames: when may a revisit reuse stored facts instead of calling vision?
#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <opencv2/imgcodecs.hpp>

#include "embedding.hpp"
#include "frame_features.hpp"
#include "scadas/memory/scene_memory.hpp"
#include "scadas/sim/camera_renderer.hpp"
#include "test_fixtures.hpp"
#include "view_signature.hpp"

namespace scadas {
namespace {

namespace fs = std::filesystem;

struct Condition {
  const char* name;
  Weather weather;
  bool night;
  double visibility_m;  // 0: the weather's default
};
const Condition kConditions[] = {
    {"clear", Weather::kClear, false, 0},     {"rain", Weather::kRain, false, 0},
    {"night", Weather::kClear, true, 0},      {"fog 40 m", Weather::kFog, false, 40},
    {"fog 70 m", Weather::kFog, false, 70},   {"fog 120 m", Weather::kFog, false, 120},
    {"fog 200 m", Weather::kFog, false, 200}, {"fog 350 m", Weather::kFog, false, 350},
};

RenderedFrame Render(const std::string& scenario, const Condition& c, int index) {
  Result<SyntheticFrame> f = SyntheticScenarioFrame(scenario, c.weather, c.night, index);
  EXPECT_TRUE(f.ok()) << f.status().ToString();
  if (c.visibility_m > 0) f->view.fog_beta = 3.912 / c.visibility_m;
  Result<RenderedFrame> r = RenderCameraFrame(f->view);
  EXPECT_TRUE(r.ok()) << r.status().ToString();
  return *r;
}

struct Seen {
  int place;
  SceneFacts facts;
  std::vector<float> signature;
};

// Every pair of frames at one place (12 places x 4 visits x 8 conditions):
// a change of weather or light must never look like the same view; fog banks
// far apart in density must not either. The figures are the ones
// memory/view_signature.cpp quotes.
class ViewSignaturePairs : public ::testing::TestWithParam<const char*> {};

TEST_P(ViewSignaturePairs, ConditionsChangesAreNeverTheSameView) {
  const std::string scenario = GetParam();
  std::vector<Seen> seen;
  for (int place = 0; place < 24; place += 2) {
    for (const Condition& c : kConditions) {
      for (int visit = 0; visit < 4; ++visit) {
        RenderedFrame r = Render(scenario, c, place + 24 * visit);
        std::optional<std::vector<float>> sig = memory::ViewSignature(r.jpeg);
        ASSERT_TRUE(sig.has_value());
        seen.push_back({place, r.facts, *sig});
      }
    }
  }
  int same = 0, same_matched = 0, changed = 0, weather_or_light_matched = 0, fog_matched = 0;
  double worst_fog_factor = 1;
  for (size_t i = 0; i < seen.size(); ++i) {
    for (size_t j = i + 1; j < seen.size(); ++j) {
      const Seen &a = seen[i], &b = seen[j];
      if (a.place != b.place) continue;
      bool match = memory::ViewDistance(a.signature, b.signature) <= 1;
      if (SameConditions(a.facts, b.facts)) {
        ++same;
        same_matched += match;
        continue;
      }
      ++changed;
      if (!match) continue;
      if (a.facts.weather != b.facts.weather || a.facts.light != b.facts.light) {
        ++weather_or_light_matched;
        ADD_FAILURE() << ToString(a.facts.weather) << "/" << ToString(a.facts.light) << " matched "
                      << ToString(b.facts.weather) << "/" << ToString(b.facts.light);
      } else {
        ++fog_matched;
        double va = a.facts.visibility_m.value_or(0), vb = b.facts.visibility_m.value_or(0);
        worst_fog_factor = std::max(worst_fog_factor, std::max(va, vb) / std::min(va, vb));
      }
    }
  }
  std::cout << "[ figures  ] " << scenario << ": same-condition pairs " << same << ", matched "
            << same_matched << " (" << 100 * same_matched / std::max(1, same)
            << " %); changed-condition pairs " << changed << ", weather/light matched "
            << weather_or_light_matched << ", fog density matched " << fog_matched << " (at most "
            << worst_fog_factor << "x apart)\n";
  EXPECT_EQ(weather_or_light_matched, 0);
  EXPECT_LE(fog_matched, changed / 500);  // under 0.2 % of changed pairs
  EXPECT_LT(worst_fog_factor, 2.0);       // only neighbouring fog banks
  // Useful, not only safe: a fair share of revisits skip vision.
  EXPECT_GE(same_matched * 5, same) << "fewer than one revisit in five would skip vision";
}

INSTANTIATE_TEST_SUITE_P(Scenarios, ViewSignaturePairs, ::testing::Values("highway", "downtown"));

TEST(ViewSignature, UndecodableFramesHaveNone) {
  EXPECT_FALSE(memory::ViewSignature("").has_value());
  EXPECT_FALSE(memory::ViewSignature("not a jpeg").has_value());
}

// A turn describes its frame once (memory/frame_features.hpp): the view
// signature comes from the half-size decode the descriptor uses. It must be
// the signature the tolerances were set on (a full decode) within a small
// part of a tolerance, on every condition and both scenarios.
TEST(ViewSignature, OneHalfSizeDecodeGivesTheFullDecodesSignature) {
  double worst = 0;
  for (const char* scenario : {"highway", "downtown"}) {
    for (const Condition& c : kConditions) {
      for (int index : {0, 7, 30}) {
        RenderedFrame r = Render(scenario, c, index);
        std::vector<unsigned char> bytes(r.jpeg.begin(), r.jpeg.end());
        cv::Mat full = cv::imdecode(bytes, cv::IMREAD_COLOR);
        ASSERT_FALSE(full.empty());
        memory::FrameFeatureSet once = memory::DescribeFrame(r.jpeg);
        ASSERT_TRUE(once.signature && once.descriptor);
        // The shared decode is the one each feature would make on its own.
        EXPECT_EQ(*once.signature, *memory::ViewSignature(r.jpeg));
        EXPECT_EQ(*once.descriptor, *memory::ImageDescriptor(r.jpeg));
        worst =
            std::max(worst, memory::ViewDistance(*once.signature, memory::ViewSignatureOf(full)));
      }
    }
  }
  std::cout << "[ figures  ] half-size against full decode: view distance at most " << worst
            << "\n";
  EXPECT_LT(worst, 0.25) << "the half-size decode moves the signature by a quarter tolerance";
}

TEST(FrameFeatures, KeepsOneFramesFeaturesUntilAnotherFrameComes) {
  RenderedFrame fog = Render("highway", kConditions[4], 0);
  RenderedFrame clear = Render("highway", kConditions[0], 0);
  memory::FrameFeatures features;
  const std::vector<float> fog_sig = *features.Of(fog.jpeg).signature;
  EXPECT_EQ(*features.Of(fog.jpeg).signature, fog_sig);
  const std::vector<float> clear_sig = *features.Of(clear.jpeg).signature;
  EXPECT_GT(memory::ViewDistance(fog_sig, clear_sig), 1);  // a new frame is described anew
  EXPECT_FALSE(features.Of("not a jpeg").signature.has_value());
  EXPECT_EQ(*features.Of(fog.jpeg).signature, fog_sig);
}

std::unique_ptr<SceneMemory> Open(const std::string& path) {
  Result<std::unique_ptr<SceneMemory>> m = SceneMemory::Open(SceneMemoryOptions{}, path);
  EXPECT_TRUE(m.ok()) << m.status().ToString();
  return m.ok() ? std::move(*m) : nullptr;
}

TEST(RecallSameView, ARevisitLikeTheLastVisitGetsItsFactsBackAndNothingElseDoes) {
  testing::TempDir dir("scadas-view");
  const std::string db_path = dir.file("memory.db");
  const Condition fog = kConditions[4];  // 70 m
  RenderedFrame first = Render("highway", fog, 0);
  Result<SyntheticFrame> where = SyntheticScenarioFrame("highway", fog.weather, false, 0);
  ASSERT_TRUE(where.ok());
  Telemetry here = where->ego;
  {
    std::unique_ptr<SceneMemory> m = Open(db_path);
    ASSERT_NE(m, nullptr);
    SceneObservation o;
    o.telemetry = here;
    o.facts = first.facts;
    o.facts.visibility_m = 65;  // what vision read then, not the truth
    o.description = "thick fog";
    o.frame = first.jpeg;
    ASSERT_TRUE(m->RecordScene(o).ok());
  }
  // A later visit: the same view redrawn (new random streaks and colours),
  // 10 m further on, after reopening the database.
  std::unique_ptr<SceneMemory> m = Open(db_path);
  ASSERT_NE(m, nullptr);
  CameraView again = where->view;
  again.fog_beta = 3.912 / fog.visibility_m;
  again.seed = 777;
  Result<RenderedFrame> revisit = RenderCameraFrame(again);
  ASSERT_TRUE(revisit.ok());
  Telemetry later = here;
  later.pos_m += 10;
  Result<std::optional<RememberedView>> hit = m->RecallSameView(later, revisit->jpeg);
  ASSERT_TRUE(hit.ok()) << hit.status().ToString();
  ASSERT_TRUE(hit->has_value()) << "the same view in the same fog was not recognised";
  EXPECT_EQ((*hit)->facts.weather, Weather::kFog);
  EXPECT_EQ((*hit)->facts.visibility_m, 65);
  EXPECT_EQ((*hit)->description, "thick fog");
  EXPECT_LE((*hit)->distance, 1.0);

  // The fog has lifted: vision must look again.
  RenderedFrame clear = Render("highway", kConditions[0], 0);
  Result<std::optional<RememberedView>> lifted = m->RecallSameView(here, clear.jpeg);
  ASSERT_TRUE(lifted.ok());
  EXPECT_FALSE(lifted->has_value());
  // Elsewhere, another lane, no frame to speak of: no remembered view.
  Telemetry far = here;
  far.pos_m += 2 * kSamePlaceRadiusM;
  Telemetry other_lane = here;
  other_lane.lane += 1;
  Telemetry other_edge = here;
  other_edge.edge = "hw_north";
  for (const Telemetry& t : {far, other_lane, other_edge}) {
    Result<std::optional<RememberedView>> none = m->RecallSameView(t, revisit->jpeg);
    ASSERT_TRUE(none.ok());
    EXPECT_FALSE(none->has_value()) << t.edge << " lane " << t.lane << " at " << t.pos_m;
  }
  Result<std::optional<RememberedView>> garbage = m->RecallSameView(here, "not a jpeg");
  ASSERT_TRUE(garbage.ok());
  EXPECT_FALSE(garbage->has_value());
}

}  // namespace
}  // namespace scadas
