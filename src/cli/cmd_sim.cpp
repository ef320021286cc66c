// scadas sim: run the SUMO bridge alone; scadas sim render: write camera
// frames with their ground truth.
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <memory>
#include <nlohmann/json.hpp>

#include "cli_common.hpp"
#include "scadas/camera_renderer.hpp"

namespace scadas::cli {
namespace {

struct RenderOptionsCli {
  std::string scenario = "highway";
  std::string weather = "clear";
  bool night = false;
  int frames = 24;
  int start = 0;
  std::string out;
};

int RunRender(const GlobalOptions& g, const RenderOptionsCli& o) {
  Weather w = Weather::kUnknown;
  if (o.weather != "mixed" && !ParseWeather(o.weather, &w)) {
    return Fail("unknown weather '" + o.weather + "' (expected clear, rain, fog or mixed)");
  }
  std::error_code ec;
  std::filesystem::create_directories(o.out, ec);
  if (ec) return Fail("cannot create " + o.out + ": " + ec.message());
  double total_ms = 0;
  for (int i = 0; i < o.frames; ++i) {
    Result<SyntheticFrame> sf = SyntheticScenarioFrame(o.scenario, w, o.night, o.start + i);
    if (!sf.ok()) return Fail(sf.status().message());
    auto t0 = std::chrono::steady_clock::now();
    Result<RenderedFrame> fr = RenderCameraFrame(sf->view);
    total_ms += std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
    if (!fr.ok()) return Fail(fr.status().message());
    char name[32];
    std::snprintf(name, sizeof name, "%04d", i);
    std::filesystem::path base = std::filesystem::path(o.out) / name;
    std::ofstream jpg(base.string() + ".jpg", std::ios::binary);
    jpg.write(fr->jpeg.data(), static_cast<std::streamsize>(fr->jpeg.size()));
    nlohmann::json truth = fr->truth;
    truth["scenario"] = o.scenario;
    truth["frame"] = o.start + i;
    truth["ego"] = sf->ego;
    truth["source"] = "synthetic";
    std::ofstream js(base.string() + ".json");
    js << truth.dump(2) << "\n";
    if (!jpg || !js) return Fail("cannot write " + base.string() + ".jpg/.json");
  }
  nlohmann::json summary{{"out", o.out},
                         {"frames", o.frames},
                         {"render_ms_mean", o.frames > 0 ? total_ms / o.frames : 0.0}};
  if (g.json) {
    std::cout << summary.dump() << "\n";
  } else {
    std::cout << "wrote " << o.frames << " frames to " << o.out << " ("
              << summary["render_ms_mean"].get<double>() << " ms a frame)\n";
  }
  return kExitOk;
}

}  // namespace

void RegisterSim(CLI::App& app, const GlobalOptions& g, Runner* run) {
  CLI::App* sim = app.add_subcommand(
      "sim", "Run the SUMO bridge alone (ZeroMQ telemetry, frames and commands), or render frames");
  auto ro = std::make_shared<RenderOptionsCli>();
  CLI::App* render = sim->add_subcommand(
      "render", "Write camera frames DIR/NNNN.jpg with their ground truth DIR/NNNN.json (no SUMO)");
  render->add_option("--scenario", ro->scenario, "highway or downtown")
      ->check(CLI::IsMember({"highway", "downtown"}))
      ->capture_default_str();
  render->add_option("--weather", ro->weather, "clear, rain, fog, or mixed (all in turn)")
      ->check(CLI::IsMember({"clear", "rain", "fog", "mixed"}))
      ->capture_default_str();
  render->add_flag("--night", ro->night, "Draw every frame at night");
  render->add_option("--frames", ro->frames, "How many frames")->check(CLI::Range(1, 100000))->capture_default_str();
  render->add_option("--start", ro->start, "Index of the first frame along the scenario")
      ->check(CLI::NonNegativeNumber);
  render->add_option("--out", ro->out, "Output directory")->required();
  *run = [&g, ro, render] {
    if (render->parsed()) return RunRender(g, *ro);
    std::cerr << "scadas sim: the bridge is not built yet; `scadas sim render` is\n";
    return kExitBadInput;
  };
}

}  // namespace scadas::cli
