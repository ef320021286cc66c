// Section 2 of the report: revisit consistency (the same question at the
// same places, memory on and off).
#include <algorithm>
#include <cmath>
#include <map>

#include "eval_context.hpp"
#include "scadas/agent.hpp"
#include "scadas/camera_renderer.hpp"
#include "scadas/local_scene_analyzer.hpp"
#include "scadas/replay.hpp"
#include "scadas/scene_memory.hpp"
#include "scadas/vehicle.hpp"

namespace scadas::eval {
namespace {

struct Recommendation {
  std::string place;
  std::string weather;
  double mph;
};

std::vector<Recommendation> RecommendationsOfSession(const std::vector<ReplayTurn>& turns,
                                                     SceneMemory* memory) {
  AgentOptions options;
  options.memory = memory;
  VirtualVehicle vehicle(Telemetry{});
  std::unique_ptr<SceneAnalyzer> vision = MakeLocalSceneAnalyzer();
  Agent agent(MakeLocalModules(), &vehicle, vision.get(), options);
  std::vector<Recommendation> out;
  for (const ReplayTurn& t : turns) {
    if (t.telemetry) (void)vehicle.Override(*t.telemetry);
    TurnInput in{t.utterance, t.scene, std::nullopt};
    if (t.frame_path) {
      Result<std::string> b = ReadFileBytes(*t.frame_path);
      if (b.ok()) in.frame = *b;
    }
    TurnTrace tr = agent.RunTurn(in);
    if (tr.metadata.intent != Intent::kRecommendSpeed || !tr.proposal) continue;
    if (!tr.proposal->arguments.contains("speed")) continue;
    // Same place: same edge, positions in the memory's same-place radius.
    double bucket = std::round(tr.telemetry.pos_m / kSamePlaceRadiusM) * kSamePlaceRadiusM;
    std::string place = tr.telemetry.edge + "@" + Fixed(bucket, 0);
    out.push_back({place, tr.scene ? std::string(ToString(tr.scene->weather)) : "unknown",
                   tr.proposal->arguments["speed"].get<double>()});
  }
  return out;
}

}  // namespace

int RevisitsSteps(const EvalOptions& o) { return 2 + static_cast<int>(o.scenarios.size()); }

void Revisits(Ctx& c) {
  c.md << "## 2. Revisit consistency\n\n"
       << "The same question asked at the same places on every pass, the driver deciding each "
          "time: recorded sessions (data/sessions) and laps of each scenario's loop in fog, rendered and analysed by the vision module, the driver accepting each proposal (fresh scene memory per run). Spread = max - min of the "
          "recommendations at a place after the first visit (the first proposal precedes any "
          "decision of the driver there). The paper reports that its recommendations drifted on "
          "revisits; it gives no spread figure.\n\n";
  if (c.o.backend != "local") {
    c.Note("--backend " + c.o.backend +
           ": the revisit section runs the local backend only in this build (recorded openai "
           "sessions are not replayed here yet).");
  }
  std::string src = SourceDir(c.o.source_dir);
  std::ofstream csv = c.Csv("revisits.csv");
  csv << "session,place,weather,memory,visit,recommended_mph\n";
  c.md << "| session | place | weather | visits | memory on (mph) | spread on | memory off (mph) | "
          "spread off |\n|---|---|---|---|---|---|---|---|\n";
  double worst_on = 0, worst_off = 0;
  auto list = [](const std::vector<double>& v) {
    std::string s;
    for (double x : v) s += (s.empty() ? "" : ", ") + Fixed(x, 0);
    return s;
  };
  auto spread = [](const std::vector<double>& v) {
    if (v.size() < 3) return 0.0;  // one visit after the first: nothing to spread
    auto [lo, hi] = std::minmax_element(v.begin() + 1, v.end());
    return *hi - *lo;
  };
  std::map<std::string, std::map<std::pair<std::string, std::string>, std::vector<double>>>
      lap_on, lap_off;
  for (const char* name : {"fog_revisits.jsonl", "revisit.jsonl"}) {
    fs::path file = fs::path(src) / "data" / "sessions" / name;
    Result<std::vector<ReplayTurn>> turns = ReadReplayFile(file.string());
    if (!turns.ok()) {
      c.Note(std::string(name) + ": " + turns.status().message());
      continue;
    }
    Result<std::unique_ptr<SceneMemory>> mem = SceneMemory::Open(
        SceneMemoryOptions{}, (c.scratch.path / (std::string(name) + ".db")).string());
    if (!mem.ok()) {
      c.Note("scene memory: " + mem.status().message());
      continue;
    }
    std::vector<Recommendation> on = RecommendationsOfSession(*turns, mem->get());
    std::vector<Recommendation> off = RecommendationsOfSession(*turns, nullptr);
    std::map<std::pair<std::string, std::string>, std::vector<double>> pon, poff;
    for (const auto& r : on) pon[{r.place, r.weather}].push_back(r.mph);
    for (const auto& r : off) poff[{r.place, r.weather}].push_back(r.mph);
    for (const auto& [key, v_on] : pon) {
      const std::vector<double>& v_off = poff[key];
      if (v_on.size() < 2) continue;  // visited once: not a revisit
      double s_on = spread(v_on), s_off = spread(v_off);
      worst_on = std::max(worst_on, s_on);
      worst_off = std::max(worst_off, s_off);
      c.md << "| " << name << " | " << key.first << " | " << key.second << " | " << v_on.size()
           << " | " << list(v_on) << " | " << Fixed(s_on, 0) << " | " << list(v_off) << " | "
           << Fixed(s_off, 0) << " |\n";
      for (size_t i = 0; i < v_on.size(); ++i)
        csv << name << "," << key.first << "," << key.second << ",on," << i + 1 << "," << v_on[i]
            << "\n";
      for (size_t i = 0; i < v_off.size(); ++i)
        csv << name << "," << key.first << "," << key.second << ",off," << i + 1 << "," << v_off[i]
            << "\n";
    }
    c.progress->Step(std::string("revisits: ") + name);
  }
  // N laps of each scenario's loop: rendered frames of the same places
  // (the synthetic loop repeats every 24 frames), through the vision module.
  const int laps = c.o.quick ? 2 : 4;
  const int places[] = {2, 8, 14, 20};
  for (const std::string& scenario : c.o.scenarios) {
    for (bool with_memory : {true, false}) {
      Result<std::unique_ptr<SceneMemory>> mem = SceneMemory::Open(
          SceneMemoryOptions{}, (c.scratch.path / (scenario + "_laps.db")).string());
      if (!mem.ok()) {
        c.Note("scene memory: " + mem.status().message());
        break;
      }
      std::unique_ptr<SceneAnalyzer> vision = MakeLocalSceneAnalyzer();
      AgentOptions ao;
      ao.memory = with_memory ? mem->get() : nullptr;
      VirtualVehicle vehicle(Telemetry{});
      Agent agent(MakeLocalModules(), &vehicle, vision.get(), ao);
      std::map<std::pair<std::string, std::string>, std::vector<double>>& into =
          with_memory ? lap_on[scenario] : lap_off[scenario];
      for (int lap = 0; lap < laps; ++lap) {
        for (int place : places) {
          Result<SyntheticFrame> f = SyntheticScenarioFrame(scenario, Weather::kFog, false,
                                                            lap * 24 + place);
          if (!f.ok()) continue;
          Result<RenderedFrame> frame = RenderCameraFrame(f->view);
          if (!frame.ok()) continue;
          nlohmann::json tel = f->ego;
          tel.erase("set_speed_mph");
          (void)vehicle.Override(tel);
          TurnTrace t = agent.RunTurn(
              {"could you recommend a safe speed for this road", std::nullopt, frame->jpeg});
          if (t.proposal && t.proposal->arguments.contains("speed")) {
            double bucket = std::round(t.telemetry.pos_m / kSamePlaceRadiusM) * kSamePlaceRadiusM;
            into[{t.telemetry.edge + "@" + Fixed(bucket, 0), "fog"}].push_back(
                t.proposal->arguments["speed"].get<double>());
            // The driver accepts every proposal.
            agent.RunTurn({"yes", std::nullopt, std::nullopt});
          }
        }
      }
    }
    for (const auto& [key, v_on] : lap_on[scenario]) {
      const std::vector<double>& v_off = lap_off[scenario][key];
      double s_on = spread(v_on), s_off = spread(v_off);
      worst_on = std::max(worst_on, s_on);
      worst_off = std::max(worst_off, s_off);
      c.md << "| " << scenario << " laps (vision) | " << key.first << " | " << key.second << " | "
           << v_on.size() << " | " << list(v_on) << " | " << Fixed(s_on, 0) << " | "
           << list(v_off) << " | " << Fixed(s_off, 0) << " |\n";
      for (size_t i = 0; i < v_on.size(); ++i)
        csv << scenario << "-laps," << key.first << "," << key.second << ",on," << i + 1 << ","
            << v_on[i] << "\n";
      for (size_t i = 0; i < v_off.size(); ++i)
        csv << scenario << "-laps," << key.first << "," << key.second << ",off," << i + 1 << ","
            << v_off[i] << "\n";
    }
    c.progress->Step("revisits: " + scenario + " laps");
  }
  c.md << "\nLargest spread at any place: **" << Fixed(worst_on, 0) << " mph with memory**, "
       << Fixed(worst_off, 0) << " mph without.\n\n";
}

}  // namespace scadas::eval
