// Section 1 of the report: the paper's road x weather speed table.
#include <algorithm>

#include "eval_context.hpp"
#include "scadas/core/speed_policy.hpp"
#include "scadas/sim/camera_renderer.hpp"
#include "scadas/vision/local_scene_analyzer.hpp"

namespace scadas::eval {
namespace {

// The paper's Table (speed recommendations, mph) for its CARLA towns.
int PaperSpeed(const std::string& scenario, Weather w) {
  bool hw = scenario == "highway";
  switch (w) {
    case Weather::kClear:
      return hw ? 65 : 45;
    case Weather::kRain:
      return hw ? 40 : 20;
    case Weather::kFog:
      return hw ? 30 : 20;
    default:
      return 0;
  }
}

}  // namespace

int SpeedTableSteps(const EvalOptions& o) { return static_cast<int>(o.scenarios.size()) * 3; }

void SpeedTable(Ctx& c) {
  c.md << "## 1. Speed recommendations by road and weather\n\n"
       << "Frames rendered by the camera renderer along each scenario's loop, analysed by the "
          "local vision module, then the speed policy with the frame's posted limit. \"Ours "
          "(vision)\" is the median over the frames (range in brackets); \"ours (truth)\" feeds "
          "the renderer's ground-truth facts to the same policy. The paper's figures are its "
          "published table (CARLA Town4 highway, Town3 downtown).\n\n";
  const int n = c.o.quick ? 2 : 6;
  std::unique_ptr<SceneAnalyzer> vision = MakeLocalSceneAnalyzer();
  std::ofstream csv = c.Csv("speed_table.csv");
  csv << "scenario,weather,frames,posted_limit_mph,ours_vision_median_mph,ours_vision_min_mph,"
         "ours_vision_max_mph,ours_truth_median_mph,paper_mph\n";
  std::ofstream dat(c.out / "speed_table.dat");
  c.md << "| scenario | weather | posted limit | ours (vision) | ours (truth) | paper |\n"
       << "|---|---|---|---|---|---|\n";
  for (const std::string& scenario : c.o.scenarios) {
    for (Weather w : {Weather::kClear, Weather::kRain, Weather::kFog}) {
      std::vector<double> by_vision, by_truth, limits;
      for (int i = 0; i < n; ++i) {
        Result<SyntheticFrame> f = SyntheticScenarioFrame(scenario, w, false, i * 3);
        if (!f.ok()) continue;
        Result<RenderedFrame> r = RenderCameraFrame(f->view);
        if (!r.ok()) continue;
        limits.push_back(PostedLimitMph(f->ego, r->facts));
        by_truth.push_back(RecommendSpeed(r->facts, f->ego).speed_mph);
        Result<SceneAnalysis> a = vision->Analyze(r->jpeg);
        if (a.ok()) by_vision.push_back(RecommendSpeed(a->facts, f->ego).speed_mph);
        LabelledFrame lf;
        lf.file = scenario + "_" + std::string(ToString(w)) + "_" + std::to_string(i * 3);
        lf.bytes = r->jpeg;
        lf.group = std::string(ToString(r->facts.road_type)) + "-" + std::string(ToString(w));
        lf.weather = r->facts.weather;
        lf.road_type = r->facts.road_type;
        lf.light = r->facts.light;
        lf.traffic = r->facts.traffic;
        lf.visibility_m = r->facts.visibility_m;
        lf.lanes = r->facts.lanes;
        lf.vehicles_ahead = r->facts.vehicles_ahead;
        c.rendered.push_back(std::move(lf));
      }
      c.progress->Step("speed table: " + scenario + " " + std::string(ToString(w)));
      if (by_truth.empty()) continue;
      double vmed = Median(by_vision), tmed = Median(by_truth), lim = Median(limits);
      double vmin = by_vision.empty() ? 0 : *std::min_element(by_vision.begin(), by_vision.end());
      double vmax = by_vision.empty() ? 0 : *std::max_element(by_vision.begin(), by_vision.end());
      int paper = PaperSpeed(scenario, w);
      csv << scenario << "," << ToString(w) << "," << by_truth.size() << "," << lim << "," << vmed
          << "," << vmin << "," << vmax << "," << tmed << "," << paper << "\n";
      dat << '"' << scenario << "\\n"
          << ToString(w) << "\" " << vmed << " " << tmed << " " << paper << "\n";
      c.md << "| " << scenario << " | " << ToString(w) << " | " << Fixed(lim, 0) << " | "
           << Fixed(vmed, 0) << " [" << Fixed(vmin, 0) << "-" << Fixed(vmax, 0) << "] | "
           << Fixed(tmed, 0) << " | " << paper << " |\n";
    }
  }
  dat.close();
  c.md << "\nOur downtown streets are posted at 25-35 mph (the posted-limit column is the median "
          "over the frames) where the paper's Town3 drove at 45, so downtown clear tops out "
          "lower. Rain and fog come from the stopping "
          "sight distance in the estimated visibility and the wet-road deceleration, not from a "
          "lookup table.\n\n";
  c.PlotOrNote("speed_table",
               "set title 'Recommended speed by road and weather'\nset bmargin 4\n"
               "set ylabel 'mph'\nset yrange [0:*]\nset style data histograms\n"
               "set style histogram clustered gap 1\nset style fill solid 0.8 border -1\n"
               "set key top right\nset grid ytics\n"
               "plot 'speed_table.dat' using 2:xtic(1) title 'ours (vision)', "
               "'' using 3 title 'ours (truth)', '' using 4 title 'paper'");
}

}  // namespace scadas::eval
