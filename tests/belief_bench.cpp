// belief_bench: what the scene belief costs per frame, and the turn's p50 /
// p99 with it (real renderer frames, the local vision analyser, the agent).
//   build/tests/belief_bench [--frames N] [--turns N]   (prints one JSON object)
// Not a test: figures, no pass/fail (docs/belief.md quotes them).
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <iostream>
#include <nlohmann/json.hpp>
#include <vector>

#include "camera_car.hpp"
#include "scadas/agent/agent.hpp"
#include "scadas/agent/scene_belief.hpp"
#include "scadas/backends/local/local_modules.hpp"
#include "scadas/sim/virtual_vehicle.hpp"
#include "scadas/vision/local_scene_analyzer.hpp"

namespace scadas {
namespace {

double NowMs() {
  return std::chrono::duration<double, std::milli>(
             std::chrono::steady_clock::now().time_since_epoch())
      .count();
}

double Percentile(std::vector<double> v, double q) {
  if (v.empty()) return 0;
  std::sort(v.begin(), v.end());
  return v[std::min(v.size() - 1, static_cast<size_t>(q * static_cast<double>(v.size())))];
}

// The belief alone: Observe, then what a turn reads (snapshot, the likeliest
// and the worst plausible facts, the same-conditions check).
nlohmann::json BeliefCost(int frames) {
  SceneBelief b;
  Telemetry t;
  t.speed_limit_mph = 65;
  t.road_type = RoadType::kHighway;
  SceneFacts stored;
  stored.road_type = RoadType::kHighway;
  stored.weather = Weather::kFog;
  stored.visibility_m = 80;
  std::vector<double> observe_us, read_us;
  for (int i = 0; i < frames; ++i) {
    SceneAnalysis a;
    a.facts = stored;
    a.facts.weather = i % 7 == 6 ? Weather::kClear : Weather::kFog;
    a.facts.visibility_m = 80 * std::pow(1.4, std::sin(i * 1.7));
    a.weather_p = WeatherProbabilities::FromCall(a.facts.weather, 0.9);
    FrameEvidence e = FrameEvidence::From(a, i * 0.5, i % 200 < 100 ? "hw_north" : "hw_west");
    double t0 = NowMs();
    b.Observe(e);
    double t1 = NowMs();
    volatile bool same = b.SameConditions(stored);
    SceneFacts w = b.WorstPlausible(t);
    BeliefSnapshot s = b.Snapshot();
    double t2 = NowMs();
    (void)same;
    (void)w;
    (void)s;
    observe_us.push_back((t1 - t0) * 1000);
    read_us.push_back((t2 - t1) * 1000);
  }
  return {{"frames", frames},
          {"observe_p50_us", Percentile(observe_us, 0.5)},
          {"observe_p99_us", Percentile(observe_us, 0.99)},
          {"turn_read_p50_us", Percentile(read_us, 0.5)},
          {"turn_read_p99_us", Percentile(read_us, 0.99)}};
}

// Whole turns: the car drives past a fog bank (8 new frames a turn, the agent
// reads the newest belief_frames of them) and the driver asks for a speed.
nlohmann::json TurnCost(int turns) {
  Result<Telemetry> start = PresetTelemetry("highway");
  testing::CameraCar car(*start);
  std::unique_ptr<SceneAnalyzer> vision = MakeLocalSceneAnalyzer();
  Agent agent(MakeLocalModules(), &car, vision.get());
  std::vector<double> turn_ms, vision_ms;
  for (int i = 0; i < turns; ++i) {
    car.Drive("hw_north", 300, testing::View(RoadType::kHighway, Weather::kFog, 80), 8);
    double t0 = NowMs();
    TurnTrace t = agent.RunTurn(
        {"could you recommend a safe speed for this road", std::nullopt, std::nullopt});
    turn_ms.push_back(NowMs() - t0);
    vision_ms.push_back(t.modules["vision"].ms);
    if (agent.pending()) agent.RunTurn({"no", std::nullopt, std::nullopt});
  }
  return {{"turns", turns},
          {"frames_read_per_turn", AgentOptions{}.belief_frames},
          {"turn_p50_ms", Percentile(turn_ms, 0.5)},
          {"turn_p99_ms", Percentile(turn_ms, 0.99)},
          {"vision_per_turn_p50_ms", Percentile(vision_ms, 0.5)},
          {"vision_per_frame_p50_ms", Percentile(vision_ms, 0.5) / AgentOptions{}.belief_frames}};
}

}  // namespace
}  // namespace scadas

int main(int argc, char** argv) {
  int frames = 100000, turns = 60;
  for (int i = 1; i + 1 < argc; i += 2) {
    if (std::strcmp(argv[i], "--frames") == 0)
      frames = std::atoi(argv[i + 1]);
    else if (std::strcmp(argv[i], "--turns") == 0)
      turns = std::atoi(argv[i + 1]);
  }
  if (frames < 1 || turns < 1) {
    std::cerr << "belief_bench: error: --frames and --turns take positive counts\n";
    return 2;
  }
  nlohmann::json j{{"belief", scadas::BeliefCost(frames)}, {"turn", scadas::TurnCost(turns)}};
  std::cout << j.dump(2) << "\n";
  return 0;
}
