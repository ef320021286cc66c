// The scene belief: frames fused over time give answers that stay put while
// the world does, move when it really changes, and never plan for more than
// the camera can honestly see.
#include "scadas/agent/scene_belief.hpp"

#include <gtest/gtest.h>

#include <cmath>

#include "scadas/core/speed_policy.hpp"

namespace scadas {
namespace {

Telemetry Highway() {
  Telemetry t;
  t.speed_limit_mph = 65;
  t.road_type = RoadType::kHighway;
  t.edge = "hw_north";
  t.set_speed_mph = 55;
  return t;
}

// A frame as the analyser reads it: a call with a confidence (how today's
// analysers give their probabilities) and a visibility estimate.
FrameEvidence Frame(double t_s, Weather call, double confidence, std::optional<double> vis,
                    Light light = Light::kDay, const std::string& road = "hw_north") {
  SceneAnalysis a;
  a.facts.road_type = RoadType::kHighway;
  a.facts.weather = call;
  a.facts.visibility_m = vis;
  a.facts.light = light;
  a.facts.traffic = Traffic::kLight;
  a.confidence = confidence;
  a.weather_p = WeatherProbabilities::FromCall(call, confidence);
  return FrameEvidence::From(a, t_s, road);
}

SceneFacts Truth(Weather w, double vis, Light light = Light::kDay) {
  SceneFacts f;
  f.road_type = RoadType::kHighway;
  f.weather = w;
  f.visibility_m = vis;
  f.light = light;
  f.traffic = Traffic::kLight;
  return f;
}

// The estimator's wander inside its measured error (x/÷ 1.4), and a wrong,
// confident "clear" every fifth frame.
double Wander(int i) { return std::pow(1.4, std::sin(i * 1.7)); }

TEST(SceneBelief, WanderInsideTheEstimatorsErrorIsNotAChange) {
  SceneBelief b;
  SceneFacts stored;
  for (int i = 0; i < 40; ++i) {
    const Weather call = i % 5 == 4 ? Weather::kClear : Weather::kFog;
    b.Observe(Frame(i * 0.5, call, 0.98, 80 * Wander(i)));
    if (i == 3) stored = b.MostLikely();
    if (i < 3) continue;
    EXPECT_EQ(b.MostLikely().weather, Weather::kFog) << "frame " << i;
    EXPECT_TRUE(b.SameConditions(stored)) << "frame " << i;
    // Never plans for more than the truth allows.
    EXPECT_LE(RecommendSpeed(b.WorstPlausible(Highway()), Highway()).speed_mph,
              RecommendSpeed(Truth(Weather::kFog, 80), Highway()).speed_mph)
        << "frame " << i;
  }
  const BeliefSnapshot s = b.Snapshot();
  EXPECT_EQ(s.frames, 40);
  EXPECT_NEAR(s.span_s, 19.5, 1e-9);
  ASSERT_TRUE(s.visibility_low_m && s.visibility_high_m);
  EXPECT_LT(*s.visibility_low_m, 80);
  EXPECT_GT(*s.visibility_high_m, 80);
}

TEST(SceneBelief, FogLiftingIsAChangeAndTheBeliefFollowsIt) {
  SceneBelief b;
  for (int i = 0; i < 10; ++i) b.Observe(Frame(i * 0.5, Weather::kFog, 0.9, 80 * Wander(i)));
  const SceneFacts fog = b.MostLikely();
  const int in_fog = RecommendSpeed(b.WorstPlausible(Highway()), Highway()).speed_mph;
  for (int i = 10; i < 16; ++i) b.Observe(Frame(i * 0.5, Weather::kFog, 0.9, 400 * Wander(i)));
  EXPECT_FALSE(b.SameConditions(fog));
  ASSERT_TRUE(b.MostLikely().visibility_m);
  EXPECT_GT(*b.MostLikely().visibility_m, 250);
  EXPECT_GT(RecommendSpeed(b.WorstPlausible(Highway()), Highway()).speed_mph, in_fog);
  EXPECT_GE(b.Snapshot().resets, 1);  // the sharp change restarted the interval
}

TEST(SceneBelief, RainStartingIsPlannedForBeforeItIsSure) {
  SceneBelief b;
  for (int i = 0; i < 10; ++i) b.Observe(Frame(i * 0.5, Weather::kClear, 0.9, 1000));
  const SceneFacts clear = b.MostLikely();
  EXPECT_TRUE(b.SameConditions(clear));
  EXPECT_EQ(b.WorstPlausible(Highway()).weather, Weather::kClear);
  b.Observe(Frame(5.0, Weather::kRain, 0.9, 300));
  b.Observe(Frame(5.5, Weather::kRain, 0.9, 300));
  // Two frames: rain is a real possibility, so the road is planned wet and
  // the driver's dry-road choice is not reused.
  EXPECT_EQ(b.WorstPlausible(Highway()).weather, Weather::kRain);
  EXPECT_FALSE(b.SameConditions(clear));
  for (int i = 12; i < 16; ++i) b.Observe(Frame(i * 0.5, Weather::kRain, 0.9, 300));
  EXPECT_EQ(b.MostLikely().weather, Weather::kRain);
}

TEST(SceneBelief, OneConfidentWrongFrameDoesNotFlipTheWeather) {
  SceneBelief b;
  for (int i = 0; i < 8; ++i) b.Observe(Frame(i * 0.5, Weather::kRain, 0.9, 300));
  b.Observe(Frame(4.0, Weather::kClear, 0.98, 1000));
  EXPECT_EQ(b.MostLikely().weather, Weather::kRain);
  EXPECT_EQ(b.WorstPlausible(Highway()).weather, Weather::kRain);
}

TEST(SceneBelief, UnsureFramesAreNoWeatherEvidence) {
  SceneBelief b;
  for (int i = 0; i < 6; ++i) b.Observe(Frame(i * 0.5, Weather::kClear, 0.9, 1000));
  const WeatherProbabilities before = b.Snapshot().weather;
  for (int i = 6; i < 12; ++i) {
    FrameEvidence e = Frame(i * 0.5, Weather::kRain, 0.99, 1000);
    e.unsure = true;  // a picture unlike what the analyser knows
    b.Observe(e);
  }
  EXPECT_NEAR(b.Snapshot().weather.Of(Weather::kRain), before.Of(Weather::kRain), 0.05);
  EXPECT_EQ(b.MostLikely().weather, Weather::kClear);
}

TEST(SceneBelief, NightFallingIsAChange) {
  SceneBelief b;
  for (int i = 0; i < 8; ++i) b.Observe(Frame(i * 0.5, Weather::kClear, 0.9, 1000));
  const SceneFacts day = b.MostLikely();
  for (int i = 8; i < 16; ++i) b.Observe(Frame(i * 0.5, Weather::kClear, 0.9, 1000, Light::kNight));
  EXPECT_EQ(b.MostLikely().light, Light::kNight);
  EXPECT_FALSE(b.SameConditions(day));
}

TEST(SceneBelief, AnotherRoadStartsTheBeliefAgain) {
  SceneBelief b;
  for (int i = 0; i < 8; ++i) b.Observe(Frame(i * 0.5, Weather::kFog, 0.9, 80, Light::kDay, "a"));
  b.Observe(Frame(4.0, Weather::kClear, 0.9, 1000, Light::kDay, "b"));
  const BeliefSnapshot s = b.Snapshot();
  EXPECT_EQ(s.frames, 1);
  EXPECT_EQ(s.resets, 1);
  ASSERT_TRUE(s.visibility_mid_m);
  EXPECT_DOUBLE_EQ(*s.visibility_mid_m, 1000);  // the old road's fog is not this road's
  EXPECT_LT(s.weather.Of(Weather::kFog), 0.15);
}

TEST(SceneBelief, OneFrameSaysSoAndPlansForTheLowEndOfItsError) {
  SceneBelief b;
  b.Observe(Frame(0, Weather::kFog, 0.9, 90));
  const BeliefSnapshot s = b.Snapshot();
  EXPECT_EQ(s.frames, 1);
  EXPECT_EQ(s.span_s, 0);
  ASSERT_TRUE(b.WorstPlausible(Highway()).visibility_m);
  EXPECT_DOUBLE_EQ(*b.WorstPlausible(Highway()).visibility_m, 60);  // 90 / 1.5
  EXPECT_NE(b.DoubtClause().find("planning for about 60 m"), std::string::npos) << b.DoubtClause();
}

TEST(SceneBelief, GivenFactsAreTheTruthNotAnEstimate) {
  SceneBelief b;
  b.Observe(FrameEvidence::FromFacts(Truth(Weather::kFog, 80), 0, "", 1.0, "replay"));
  EXPECT_EQ(b.WorstPlausible(Highway()), Truth(Weather::kFog, 80));
  EXPECT_EQ(b.DoubtClause(), "");
}

TEST(SceneBelief, DoubtAboutRainIsSaidAndAskedWhenItCostsTenMph) {
  SceneBelief b;
  SceneAnalysis a;
  a.facts = Truth(Weather::kClear, 1000);
  // A calibrated analyser, unsure between clear and rain.
  a.weather_p.p.assign(WeatherCount(), 0);
  a.weather_p.p[WeatherIndex(Weather::kClear)] = 0.65;
  a.weather_p.p[WeatherIndex(Weather::kRain)] = 0.3;
  a.weather_p.p[WeatherIndex(Weather::kFog)] = 0.05;
  for (int i = 0; i < 3; ++i) b.Observe(FrameEvidence::From(a, i * 0.5, "hw_north"));
  EXPECT_EQ(b.MostLikely().weather, Weather::kClear);
  EXPECT_EQ(b.WorstPlausible(Highway()).weather, Weather::kRain);
  const std::string words = DoubtWords(b, Highway());
  EXPECT_NE(words.find("I can't tell for sure whether it's raining, so I'm assuming a wet road"),
            std::string::npos)
      << words;
  EXPECT_NE(words.find("Is it raining?"), std::string::npos) << words;  // 65 dry vs 40 wet
  // The driver's answer is a fact: no doubt left, no question.
  b.TellWeather(Weather::kClear, 2.0);
  EXPECT_EQ(b.WorstPlausible(Highway()).weather, Weather::kClear);
  EXPECT_EQ(DoubtWords(b, Highway()), "");
}

TEST(SceneBelief, HearsTheDriversWeatherAnswerAndNothingElse) {
  EXPECT_EQ(HeardWeatherFact("It's raining"), Weather::kRain);
  EXPECT_EQ(HeardWeatherFact("yes, it is raining."), Weather::kRain);
  EXPECT_EQ(HeardWeatherFact("no it's dry"), Weather::kClear);
  EXPECT_EQ(HeardWeatherFact("it's foggy"), Weather::kFog);
  EXPECT_EQ(HeardWeatherFact("yes"), std::nullopt);  // stays a confirmation
  EXPECT_EQ(HeardWeatherFact("is it raining"), std::nullopt);
  EXPECT_EQ(HeardWeatherFact("set the speed to 40"), std::nullopt);
}

// ---- The car's own signals as evidence ----

// The wipers on an autumn day (12 C: too warm for snow, which the
// thermometer rules out).
CarSignals Wiping(Wipers w) {
  CarSignals s;
  s.wipers = w;
  s.wipers_auto = false;
  s.fog_lights = false;
  s.headlights = false;
  s.outside_temp_c = 12;
  return s;
}

TEST(SceneBelief, WipersOnOutweighAConfidentClearCameraAndSayWhy) {
  SceneBelief b;
  for (int i = 0; i < 12; ++i) b.Observe(Frame(i * 0.5, Weather::kClear, 0.95, std::nullopt));
  ASSERT_EQ(b.WorstPlausible(Highway()).weather, Weather::kClear);  // the camera alone: dry
  b.ObserveSignals(Wiping(Wipers::kLow));
  const BeliefSnapshot s = b.Snapshot();
  EXPECT_GT(s.camera_weather.Of(Weather::kClear),
            0.95);  // the camera's own reading is kept and shown
  ASSERT_TRUE(s.signals_likelihood);
  EXPECT_LT(s.signals_likelihood->Of(Weather::kClear), 0.05);
  EXPECT_GT(s.signals_likelihood->Of(Weather::kRain), 2 * s.signals_likelihood->Of(Weather::kFog));
  EXPECT_GE(s.weather.Of(Weather::kRain), b.params().plausible);
  EXPECT_LT(s.weather.Of(Weather::kSnow), 0.01);  // 12 C
  const SceneFacts planned = b.WorstPlausible(Highway());
  EXPECT_EQ(planned.weather, Weather::kRain);
  EXPECT_LT(RecommendSpeed(planned, Highway()).speed_mph,
            RecommendSpeed(Truth(Weather::kClear, 1000), Highway()).speed_mph);
  EXPECT_EQ(b.DoubtClause(),
            "your wipers are on, so I'm assuming a wet road although the camera sees a dry one");
  const std::string words = DoubtWords(b, Highway());
  EXPECT_EQ(words.find("Is it raining?"), std::string::npos) << words;  // the wipers answered
  EXPECT_EQ(words.find("I can't tell"), std::string::npos) << words;
}

TEST(SceneBelief, FasterWipersAreStrongerEvidence) {
  double rain[4];
  const Wipers speeds[] = {Wipers::kOff, Wipers::kIntermittent, Wipers::kLow, Wipers::kHigh};
  for (int k = 0; k < 4; ++k) {
    SceneBelief b;
    for (int i = 0; i < 6; ++i) b.Observe(Frame(i * 0.5, Weather::kClear, 0.95, std::nullopt));
    b.ObserveSignals(Wiping(speeds[k]));
    rain[k] = b.Snapshot().weather.Of(Weather::kRain);
  }
  EXPECT_LT(rain[0], 0.05);  // off: the camera's reading, untouched
  EXPECT_GE(rain[1], 0.15);  // even intermittent wiping makes rain a real possibility
  EXPECT_LT(rain[1], rain[2]);
  EXPECT_LT(rain[2], rain[3]);
}

TEST(SceneBelief, WipersOffProveNothing) {
  // A rain frame the camera reads at 0.7: with the wipers off, exactly the
  // camera's belief, as with no signals reported at all.
  SceneBelief off, unknown;
  for (int i = 0; i < 4; ++i) {
    off.Observe(Frame(i * 0.5, Weather::kRain, 0.7, std::nullopt));
    unknown.Observe(Frame(i * 0.5, Weather::kRain, 0.7, std::nullopt));
  }
  CarSignals wipers_off = Wiping(Wipers::kOff);
  wipers_off.outside_temp_c.reset();  // the thermometer is evidence of its own (snow)
  off.ObserveSignals(wipers_off);
  EXPECT_DOUBLE_EQ(off.Snapshot().weather.Of(Weather::kRain),
                   unknown.Snapshot().weather.Of(Weather::kRain));
  EXPECT_FALSE(off.Snapshot().signals_likelihood);
  EXPECT_EQ(off.WorstPlausible(Highway()).weather, Weather::kRain);
}

TEST(SceneBelief, RepeatedFramesNeitherWashOutNorCompoundTheWipers) {
  SceneBelief b;
  b.ObserveSignals(Wiping(Wipers::kIntermittent));
  std::vector<double> rain;
  for (int i = 0; i < 120; ++i) {  // a minute of confident "clear" frames, the wipers on throughout
    b.Observe(Frame(i * 0.5, Weather::kClear, 0.95, std::nullopt));
    b.ObserveSignals(Wiping(Wipers::kIntermittent));  // the turn passes the state again and again
    rain.push_back(b.Snapshot().weather.Of(Weather::kRain));
  }
  // Weighed once on the camera's belief of now: it settles, neither
  // falling under "plausible" as clear frames pile up nor climbing to certainty.
  EXPECT_GE(rain.back(), b.params().plausible);
  EXPECT_LT(rain.back(), 0.6);
  EXPECT_NEAR(rain[20], rain.back(), 0.01);
  // And the other way: rain frames with the wipers on do not run to 1.0.
  SceneBelief wet;
  for (int i = 0; i < 120; ++i) {
    wet.Observe(Frame(i * 0.5, Weather::kRain, 0.9, std::nullopt));
    wet.ObserveSignals(Wiping(Wipers::kHigh));
  }
  EXPECT_LT(wet.Snapshot().weather.Of(Weather::kClear) + wet.Snapshot().weather.Of(Weather::kFog),
            0.05);
  EXPECT_GT(wet.Snapshot().weather.Of(Weather::kClear), 0.0);
}

TEST(SceneBelief, FogLightsMakeFogLikelyAndTheCameraFogCountsWithWipersOff) {
  SceneBelief b;
  for (int i = 0; i < 8; ++i) b.Observe(Frame(i * 0.5, Weather::kClear, 0.95, std::nullopt));
  CarSignals s = Wiping(Wipers::kOff);
  s.fog_lights = true;
  b.ObserveSignals(s);
  EXPECT_GE(b.Snapshot().weather.Of(Weather::kFog), b.params().plausible);
  EXPECT_TRUE(WetsTheRoad(b.WorstPlausible(Highway()).weather));
  EXPECT_EQ(DoubtWords(b, Highway()), "Your fog lights are on, so I'm allowing for fog.");
  // Fog on the camera, wipers off, fog lights off: the fog plan, and no word on the signals.
  SceneBelief fog;
  for (int i = 0; i < 8; ++i) fog.Observe(Frame(i * 0.5, Weather::kFog, 0.9, 80 * Wander(i)));
  fog.ObserveSignals(Wiping(Wipers::kOff));
  EXPECT_EQ(fog.WorstPlausible(Highway()).weather, Weather::kFog);
  const std::string words = DoubtWords(fog, Highway());
  EXPECT_EQ(words.find("wipers"), std::string::npos) << words;
  EXPECT_EQ(words.find("fog lights"), std::string::npos) << words;
}

TEST(SceneBelief, HeadlightsAreCarriedButNotWeighed) {
  // By day many drive with them always, at night everyone does: the
  // camera's belief stays exactly as it is, by day and by night.
  for (Light light : {Light::kDay, Light::kNight}) {
    SceneBelief with, without;
    for (int i = 0; i < 2; ++i) {  // two frames: a thin belief, easy to tip
      with.Observe(Frame(i * 0.5, Weather::kClear, 0.8, std::nullopt, light));
      without.Observe(Frame(i * 0.5, Weather::kClear, 0.8, std::nullopt, light));
    }
    CarSignals s = Wiping(Wipers::kOff);
    s.outside_temp_c.reset();  // the thermometer is evidence of its own (snow)
    s.headlights = true;
    with.ObserveSignals(s);
    EXPECT_DOUBLE_EQ(with.Snapshot().weather.Of(Weather::kFog),
                     without.Snapshot().weather.Of(Weather::kFog));
    EXPECT_FALSE(with.Snapshot().signals_likelihood);
    EXPECT_EQ(with.Snapshot().signals.headlights, true);  // shown all the same
    EXPECT_EQ(with.WorstPlausible(Highway()).weather, without.WorstPlausible(Highway()).weather);
  }
}

TEST(SceneBelief, WipersInFreezingAirAllowForASnowCoveredRoad) {
  SceneBelief b;
  for (int i = 0; i < 12; ++i) b.Observe(Frame(i * 0.5, Weather::kClear, 0.95, std::nullopt));
  CarSignals cold = Wiping(Wipers::kLow);
  cold.outside_temp_c = -2;
  b.ObserveSignals(cold);
  EXPECT_GE(b.Snapshot().weather.Of(Weather::kSnow), b.params().plausible);
  const SceneFacts planned = b.WorstPlausible(Highway());
  EXPECT_EQ(planned.weather, Weather::kSnow);
  // Half the limit at most on packed snow, below the wet road's two thirds.
  EXPECT_LE(RecommendSpeed(planned, Highway()).speed_mph, 0.5 * 65);
  // The reply says which road it assumes, the snow-covered one, not a wet one.
  const std::string doubt = DoubtWords(b, Highway());
  EXPECT_NE(doubt.find("wipers are on, so I'm assuming a snow-covered road"), std::string::npos)
      << doubt;
  EXPECT_EQ(doubt.find("wet"), std::string::npos) << doubt;
  // The same wipers without a thermometer leave snow plausible too; at 12 C it is not.
  CarSignals warm = cold;
  warm.outside_temp_c = 12;
  b.ObserveSignals(warm);
  EXPECT_EQ(b.WorstPlausible(Highway()).weather, Weather::kRain);
  EXPECT_NE(DoubtWords(b, Highway()).find("so I'm assuming a wet road"), std::string::npos)
      << DoubtWords(b, Highway());
}

TEST(SceneBelief, TheDriversWordAndGivenFactsOverrideTheSignals) {
  SceneBelief b;
  for (int i = 0; i < 4; ++i) b.Observe(Frame(i * 0.5, Weather::kClear, 0.95, std::nullopt));
  b.ObserveSignals(Wiping(Wipers::kHigh));
  ASSERT_EQ(b.WorstPlausible(Highway()).weather, Weather::kRain);
  b.TellWeather(Weather::kClear, 3);  // "it's dry" (the washer was on)
  EXPECT_EQ(b.WorstPlausible(Highway()).weather, Weather::kClear);
  EXPECT_EQ(DoubtWords(b, Highway()), "");
  SceneBelief given;
  given.ObserveSignals(Wiping(Wipers::kHigh));
  given.Observe(FrameEvidence::FromFacts(Truth(Weather::kClear, 1000), 0, "hw_north", 1, "replay"));
  EXPECT_EQ(given.WorstPlausible(Highway()).weather, Weather::kClear);
}

TEST(SceneBelief, SignalsAloneSpeakWithoutACamera) {
  SceneBelief b;
  EXPECT_TRUE(b.empty());
  b.ObserveSignals(Wiping(Wipers::kOff));
  EXPECT_TRUE(b.empty());  // nothing on: nothing to go by
  b.ObserveSignals(Wiping(Wipers::kLow));
  EXPECT_FALSE(b.empty());
  EXPECT_EQ(b.Snapshot().weather_call, Weather::kRain);
  EXPECT_EQ(b.DoubtClause(), "your wipers are on, so I'm assuming a wet road");
  // A reset (another road) keeps them: they are the car's, not the view's.
  b.Reset("another road");
  EXPECT_EQ(b.Snapshot().weather_call, Weather::kRain);
}

}  // namespace
}  // namespace scadas
