// Section 3 of the report, first half: latency per module of the local
// backend by service type (section_model_latency.cpp has the second half).
#include <map>

#include "eval_context.hpp"
#include "scadas/agent/agent.hpp"
#include "scadas/backends/local/local_modules.hpp"
#include "scadas/core/vehicle.hpp"
#include "scadas/sim/camera_renderer.hpp"
#include "scadas/sim/virtual_vehicle.hpp"
#include "scadas/vision/local_scene_analyzer.hpp"

namespace scadas::eval {

void LocalLatency(Ctx& c) {
  c.md << "## 3. Latency per module\n\n### Local backend, by service type\n\n"
       << "Mean wall time per module (ms) measured in the turns' traces on this machine, local "
          "backend with the local vision module on rendered frames, no scene memory.\n\n";
  const int reps = c.o.quick ? 2 : 10;
  std::unique_ptr<SceneAnalyzer> vision = MakeLocalSceneAnalyzer();
  std::map<std::string, std::map<std::string, std::vector<double>>> ms;  // service -> module
  std::map<std::string, int> turns_of;
  for (int r = 0; r < reps; ++r) {
    Result<SyntheticFrame> f =
        SyntheticScenarioFrame(r % 2 ? "downtown" : "highway", Weather::kUnknown, false, r);
    if (!f.ok()) continue;
    Result<RenderedFrame> frame = RenderCameraFrame(f->view);
    if (!frame.ok()) continue;
    VirtualVehicle vehicle(f->ego);
    Agent agent(MakeLocalModules(), &vehicle, vision.get());
    const std::pair<const char*, bool> script[] = {
        {"could you recommend a safe speed for this road", true},
        {"what is my set speed", false},
        {"set the speed to 30", false},
        {"yes", false},
        {"what's the weather like ahead", true},
    };
    for (const auto& [utterance, with_frame] : script) {
      TurnInput in{utterance, std::nullopt, std::nullopt};
      if (with_frame) in.frame = frame->jpeg;
      TurnTrace t = agent.RunTurn(in);
      ++turns_of[t.service];
      for (const char* m : {"refiner", "vision", "actuator", "responder"}) {
        auto it = t.modules.find(m);
        ms[t.service][m].push_back(it == t.modules.end() ? 0 : it->second.ms);
      }
    }
    c.progress->Show("latency: local run " + std::to_string(r + 1));
  }
  c.progress->Step("latency: local backend");
  std::ofstream csv = c.Csv("latency_local.csv");
  std::ofstream dat(c.out / "latency_local.dat");
  csv << "service,turns,refiner_ms,vision_ms,actuator_ms,responder_ms,total_ms\n";
  c.md << "| service | turns | refiner | vision | actuator | responder | total |\n"
       << "|---|---|---|---|---|---|---|\n";
  for (const char* service : {"conversational", "conversational_adas", "scene_aware"}) {
    if (!ms.count(service)) continue;
    double total = 0;
    std::vector<double> means;
    for (const char* m : {"refiner", "vision", "actuator", "responder"}) {
      means.push_back(Mean(ms[service][m]));
      total += means.back();
    }
    csv << service << "," << turns_of[service];
    dat << service;
    c.md << "| " << service << " | " << turns_of[service];
    for (double v : means) {
      csv << "," << Fixed(v, 3);
      dat << " " << Fixed(v, 3);
      c.md << " | " << Fixed(v, 2);
    }
    csv << "," << Fixed(total, 3) << "\n";
    dat << "\n";
    c.md << " | " << Fixed(total, 2) << " |\n";
  }
  dat.close();
  c.md << "\nThe paper measured its GPT-4o chain at seconds per module (vision 8-17 s); the "
          "local backend answers in milliseconds, the vision module dominating.\n\n";
  c.PlotOrNote("latency_local",
               "set title 'Local backend: latency per module by service type'\n"
               "set ylabel 'ms per turn'\nset style data histograms\n"
               "set style histogram rowstacked\nset style fill solid 0.8 border -1\n"
               "set boxwidth 0.6\nset key top left\nset grid ytics\nset yrange [0:*]\n"
               "plot 'latency_local.dat' using 2:xtic(1) title 'refiner', '' using 3 title "
               "'vision', '' using 4 title 'actuator', '' using 5 title 'responder'");
}

}  // namespace scadas::eval
