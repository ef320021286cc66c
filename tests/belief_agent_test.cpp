// The agent with the scene belief, a real camera renderer, the local vision
// analyser and a scene memory on disk: laps past one place whose conditions
// stay, then change (fog lifting, rain starting). The recommendation stays
// while the world does and changes, saying why, when it really changes.
#include <gtest/gtest.h>

#include <cmath>
#include <nlohmann/json.hpp>

#include "camera_car.hpp"
#include "scadas/agent/agent.hpp"
#include "scadas/backends/local/local_modules.hpp"
#include "scadas/core/responder.hpp"
#include "scadas/memory/scene_memory.hpp"
#include "scadas/sim/virtual_vehicle.hpp"
#include "scadas/vision/local_scene_analyzer.hpp"
#include "test_fixtures.hpp"

namespace scadas {
namespace {

using testing::CameraCar;
using testing::TempDir;
using testing::View;

// The speed a recommendation turn recommends: its proposal, else the set
// speed it said already fits.
double Recommended(const TurnTrace& t) {
  if (t.proposal && t.proposal->name == "set_speed") return t.proposal->arguments["speed"];
  return std::round(t.telemetry.set_speed_mph.value_or(-1));
}

constexpr const char* kAsk = "could you recommend a safe speed for this road";

struct Script {
  std::string scenario;  // highway | downtown
  std::string place;
  RoadType road;
  CameraView before, after;  // the conditions of laps 1-2, and of lap 3
  std::string why;           // what the lap-3 reply must say changed
};

// Three laps past one place: the driver accepts on lap 1; lap 2 (same
// conditions) must give the same value; lap 3 (changed) must differ and say why.
void RunScript(const Script& s, const std::string& db) {
  Result<Telemetry> start = PresetTelemetry(s.scenario);
  ASSERT_TRUE(start.ok());
  CameraCar car(*start);
  Result<std::unique_ptr<SceneMemory>> memory = SceneMemory::Open({}, db);
  ASSERT_TRUE(memory.ok()) << memory.status().ToString();
  std::unique_ptr<SceneAnalyzer> vision = MakeLocalSceneAnalyzer();
  AgentOptions o;
  o.memory = memory->get();
  Agent agent(MakeLocalModules(), &car, vision.get(), o);
  std::vector<double> recommended;
  std::vector<std::string> replies;
  for (int lap = 1; lap <= 3; ++lap) {
    car.Drive("elsewhere", 100, View(s.road, Weather::kClear, 0), 6);
    car.Drive(s.place, 300, lap < 3 ? s.before : s.after, 8);
    TurnTrace t = agent.RunTurn({kAsk, std::nullopt, std::nullopt});
    ASSERT_TRUE(t.belief.has_value());
    EXPECT_GE(t.belief->frames, 2) << "the turn rests on the frames of this place";
    recommended.push_back(Recommended(t));
    replies.push_back(t.response);
    if (agent.pending()) agent.RunTurn({"yes please", std::nullopt, std::nullopt});
  }
  const std::string label = s.scenario + " " + s.why;
  EXPECT_EQ(recommended[0], recommended[1]) << label << ": " << replies[1];
  EXPECT_NE(recommended[2], recommended[1]) << label << ": " << replies[2];
  EXPECT_NE(replies[2].find(s.why), std::string::npos) << label << ": " << replies[2];
  EXPECT_NE(replies[2].find("so I worked it out again"), std::string::npos) << replies[2];
}

TEST(BeliefAgent, FogLiftingAtAPlaceChangesTheRecommendationAndSaysWhy) {
  // On the highway fog thinning from 80 to 400 m raises the speed. Downtown
  // (35 mph) fog at 400 m still wets the road, and the wet cap gives the same
  // 20 as fog at 80 m (the policy on the true facts too), so there the fog
  // lifts altogether.
  {
    TempDir dir;
    RunScript(
        {"highway", "place_1", RoadType::kHighway, View(RoadType::kHighway, Weather::kFog, 80),
         View(RoadType::kHighway, Weather::kFog, 400), "visibility is"},
        dir.file("memory.db"));
  }
  TempDir dir;
  RunScript({"downtown", "place_1", RoadType::kUrban, View(RoadType::kUrban, Weather::kFog, 80),
             View(RoadType::kUrban, Weather::kClear, 0), "visibility is"},
            dir.file("memory.db"));
}

TEST(BeliefAgent, RainStartingAtAPlaceChangesTheRecommendationAndSaysWhy) {
  for (const auto& [scenario, road] :
       {std::pair{"highway", RoadType::kHighway}, std::pair{"downtown", RoadType::kUrban}}) {
    TempDir dir;
    RunScript({scenario, "place_1", road, View(road, Weather::kClear, 0),
               View(road, Weather::kRain, 0), "it is raining"},
              dir.file("memory.db"));
  }
}

TEST(BeliefAgent, TheDriversWeatherAnswerIsAFactTheTurnUsesAndMemoryKeeps) {
  TempDir dir;
  Result<Telemetry> start = PresetTelemetry("highway");
  ASSERT_TRUE(start.ok());
  CameraCar car(*start);
  Result<std::unique_ptr<SceneMemory>> memory = SceneMemory::Open({}, dir.file("m.db"));
  ASSERT_TRUE(memory.ok());
  std::unique_ptr<SceneAnalyzer> vision = MakeLocalSceneAnalyzer();
  AgentOptions o;
  o.memory = memory->get();
  Agent agent(MakeLocalModules(), &car, vision.get(), o);
  car.Drive("hw_north", 300, View(RoadType::kHighway, Weather::kClear, 0), 6);
  TurnTrace dry = agent.RunTurn({kAsk, std::nullopt, std::nullopt});
  TurnTrace wet = agent.RunTurn({"it's raining", std::nullopt, std::nullopt});
  EXPECT_NE(wet.response.find("it's raining"), std::string::npos) << wet.response;
  ASSERT_TRUE(wet.belief && wet.belief->driver_weather);
  EXPECT_EQ(*wet.belief->driver_weather, Weather::kRain);
  EXPECT_LT(Recommended(wet), Recommended(dry)) << wet.response;
  AuditFilter f;
  f.weather = Weather::kRain;
  Result<std::vector<AuditEntry>> rows = (*memory)->Audit(f);
  ASSERT_TRUE(rows.ok());
  EXPECT_FALSE(rows->empty()) << "the driver's word is stored for this place and time";
}

// A camera whose analyser reads every frame clear at 0.95, as the local
// analyser reads some real rain photos (issue 25): the seam where the test
// puts a confident wrong reading, so what is under test is the fusion.
class ConfidentlyClear final : public SceneAnalyzer {
 public:
  Result<SceneAnalysis> Analyze(const std::string&) override {
    SceneAnalysis a;
    a.facts.road_type = RoadType::kHighway;
    a.facts.weather = Weather::kClear;
    a.facts.light = Light::kDay;
    a.facts.traffic = Traffic::kLight;
    a.confidence = 0.95;
    a.weather_p.p.assign(WeatherCount(), 0);
    a.weather_p.p[WeatherIndex(Weather::kClear)] = 0.95;
    a.weather_p.p[WeatherIndex(Weather::kRain)] = 0.03;
    a.weather_p.p[WeatherIndex(Weather::kFog)] = 0.02;
    a.description = Describe(a.facts);
    return a;
  }
};

TEST(BeliefAgent, WipersRunningOutweighACameraReadingClearAt095AndTheReplySaysWhy) {
  Result<Telemetry> start = PresetTelemetry("highway");
  ASSERT_TRUE(start.ok());
  ConfidentlyClear vision;
  const SpeedPolicyParams policy;
  SceneFacts wet;
  wet.road_type = RoadType::kHighway;
  wet.weather = Weather::kRain;
  wet.light = Light::kDay;
  const int wet_mph = RecommendSpeed(wet, *start, policy).speed_mph;
  for (const char* wipers : {"off", "low"}) {
    CameraCar car(*start);
    ASSERT_TRUE(
        car.SetSignals({{"wipers", wipers}, {"fog_lights", false}, {"outside_temp_c", 12}}).ok());
    Agent agent(MakeLocalModules(), &car, &vision, AgentOptions{});
    car.Drive("hw_south", 300, View(RoadType::kHighway, Weather::kRain, 0), 8);
    TurnTrace t = agent.RunTurn({kAsk, std::nullopt, std::nullopt});
    ASSERT_TRUE(t.belief.has_value());
    EXPECT_GT(t.belief->camera_weather.Of(Weather::kClear), 0.95)
        << "the camera's own reading is shown";
    nlohmann::json j = t;
    EXPECT_EQ(j["context"]["belief"]["signals"]["wipers"], wipers) << j["context"]["belief"].dump();
    if (std::string(wipers) == "off") {
      // Off proves nothing, so the camera's dry reading stands: the dry plan.
      EXPECT_GT(Recommended(t), wet_mph) << t.response;
      EXPECT_EQ(t.response.find("wipers"), std::string::npos) << t.response;
      continue;
    }
    ASSERT_TRUE(t.planned_scene.has_value());
    EXPECT_TRUE(WetsTheRoad(t.planned_scene->weather)) << t.response;
    EXPECT_EQ(Recommended(t), wet_mph) << t.response;
    EXPECT_NE(t.response.find("our wipers are on, so I'm assuming a wet road"), std::string::npos)
        << t.response;
    EXPECT_FALSE(j["context"]["belief"]["signals_likelihood"].is_null());
  }
}

// A model words its closing question its own way; what the agent adds (here
// the wipers' doubt) still comes before the question, which still ends the reply.
class ModelWordedQuestion final : public Responder {
 public:
  static constexpr std::string_view kQuestion = "Shall I set that for you?";
  explicit ModelWordedQuestion(std::unique_ptr<Responder> inner) : inner_(std::move(inner)) {}
  Result<Response> Respond(const RefinedQuery& q, const TurnContext& c) override {
    Result<Response> r = inner_->Respond(q, c);
    if (r.ok()) {
      const size_t at = r->text.find(kApplyQuestion);
      if (at != std::string::npos) r->text.replace(at, kApplyQuestion.size(), kQuestion);
    }
    return r;
  }

 private:
  std::unique_ptr<Responder> inner_;
};

TEST(BeliefAgent, TheDoubtIsSaidBeforeTheClosingQuestionHoweverTheModelWordsIt) {
  Result<Telemetry> start = PresetTelemetry("highway");
  ASSERT_TRUE(start.ok());
  ConfidentlyClear vision;
  CameraCar car(*start);
  ASSERT_TRUE(car.SetSignals({{"wipers", "low"}, {"fog_lights", false}}).ok());
  AgentModules m = MakeLocalModules();
  m.responder = std::make_unique<ModelWordedQuestion>(std::move(m.responder));
  Agent agent(std::move(m), &car, &vision, AgentOptions{});
  car.Drive("hw_south", 300, View(RoadType::kHighway, Weather::kRain, 0), 8);
  TurnTrace t = agent.RunTurn({kAsk, std::nullopt, std::nullopt});
  const std::string q(ModelWordedQuestion::kQuestion);
  const size_t doubt = t.response.find("our wipers are on, so I'm assuming a wet road");
  const size_t ask = t.response.find(q);
  ASSERT_NE(doubt, std::string::npos) << t.response;
  ASSERT_NE(ask, std::string::npos) << t.response;
  EXPECT_LT(doubt, ask) << t.response;
  EXPECT_EQ(t.response.substr(t.response.size() - q.size()), q) << t.response;
}

TEST(BeliefAgent, WipersOffInFogTheCamerasFogStillCounts) {
  Result<Telemetry> start = PresetTelemetry("highway");
  ASSERT_TRUE(start.ok());
  CameraCar car(*start);
  ASSERT_TRUE(
      car.SetSignals({{"wipers", "off"}, {"fog_lights", false}, {"headlights", false}}).ok());
  std::unique_ptr<SceneAnalyzer> vision = MakeLocalSceneAnalyzer();
  Agent agent(MakeLocalModules(), &car, vision.get(), AgentOptions{});
  car.Drive("hw_north", 300, View(RoadType::kHighway, Weather::kFog, 80), 8);
  TurnTrace t = agent.RunTurn({kAsk, std::nullopt, std::nullopt});
  ASSERT_TRUE(t.belief && t.planned_scene);
  EXPECT_FALSE(t.belief->signals_likelihood) << "nothing on: the camera's belief as it is";
  EXPECT_EQ(t.planned_scene->weather, Weather::kFog) << t.response;
  ASSERT_TRUE(t.planned_scene->visibility_m);
  EXPECT_LT(*t.planned_scene->visibility_m, 120) << t.response;
  EXPECT_EQ(Recommended(t), RecommendSpeed(*t.planned_scene, *start).speed_mph) << t.response;
  EXPECT_LE(Recommended(t), 35) << t.response;  // fog at 80 m, not the wet road's 40
  EXPECT_EQ(t.response.find("wipers"), std::string::npos) << t.response;
  EXPECT_EQ(t.response.find("fog lights"), std::string::npos) << t.response;
}

}  // namespace
}  // namespace scadas
