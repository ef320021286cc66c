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
#include "scadas/core/road_conditions.hpp"
#include "scadas/sim/camera_renderer.hpp"
#include "scadas/sim/sim_bridge.hpp"
#include "stop_signals.hpp"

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
    return Fail("unknown weather '" + o.weather + "' (expected " + JoinWeatherWords(", ", ", ") +
                " or mixed)");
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
    total_ms +=
        std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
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

struct BridgeCli {
  std::string scenario = "highway";
  std::string weather;
  double visibility_m = 0;
  bool night = false;
  std::string sumocfg;
  std::string ego = "ego";
  std::string pub = kDefaultTelemetryEndpoint;
  std::string rep = kDefaultCommandEndpoint;
  double telemetry_hz = 10;
  double frame_hz = 2;
  double pace = 1;
  double duration_s = 0;
  std::uint32_t driver_seed = 1;
};

int RunBridge(const GlobalOptions& g, const BridgeCli& o) {
  BridgeOptions b;
  b.scenario = o.sumocfg.empty() ? o.scenario : "";
  b.sumocfg = o.sumocfg;
  b.ego_id = o.ego;
  if (!o.weather.empty()) {
    Weather w;
    if (!ParseWeather(o.weather, &w)) return Fail("unknown weather '" + o.weather + "'");
    b.weather = w;
    if (o.visibility_m > 0) b.visibility_m = o.visibility_m;
  } else if (o.visibility_m > 0) {
    return Fail("--visibility needs --weather");
  }
  b.night = o.night;
  b.driver_seed = o.driver_seed;
  b.pub_endpoint = o.pub;
  b.rep_endpoint = o.rep;
  b.telemetry_hz = o.telemetry_hz;
  b.frame_hz = o.frame_hz;
  b.pace = o.pace;
  b.max_sim_s = o.duration_s;
  // Ctrl-C or SIGTERM ends the run like --duration does: rates printed, exit 0.
  InstallStopSignals();
  b.stop = &StopFlag();
  Result<std::unique_ptr<SimBridge>> bridge = SimBridge::Start(b);
  if (!bridge.ok()) return Fail(bridge.status().message());
  std::cerr << "scadas sim: " << (o.sumocfg.empty() ? o.scenario : o.sumocfg) << ", ego '" << o.ego
            << "', telemetry and frames on " << o.pub << ", commands on " << o.rep
            << " (Ctrl-C stops)\n";
  Status s = (*bridge)->Run();
  if (StopRequested()) std::cerr << "scadas sim: stopped by " << StopSignalName() << "\n";
  BridgeStats st = (*bridge)->stats();
  nlohmann::json j = st;
  j["ok"] = s.ok();
  if (!s.ok()) j["error"] = s.message();
  if (g.json) {
    std::cout << j.dump() << "\n";
  } else {
    std::printf(
        "simulated %.1f s; since the ego entered, %.1f s wall: %ld telemetry (%.1f/s), "
        "%ld frames (%.1f/s, %.1f ms each), %ld commands; CPU: bridge %.1f%%, sumo %.1f%% of one "
        "core\n",
        st.sim_s, st.wall_s, st.telemetry, j["telemetry_per_s"].get<double>(), st.frames,
        j["frames_per_s"].get<double>(), st.render_ms, st.commands,
        100 * j["cpu_share"].get<double>(), 100 * j["sumo_cpu_share"].get<double>());
  }
  if (!s.ok()) {
    std::cerr << "scadas sim: error: " << s.message() << "\n";
    return 1;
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
  std::vector<std::string> render_weathers = WeatherWords();
  render_weathers.push_back("mixed");
  render
      ->add_option("--weather", ro->weather,
                   JoinWeatherWords(", ", ", ") + ", or mixed (all in turn)")
      ->check(CLI::IsMember(render_weathers))
      ->capture_default_str();
  render->add_flag("--night", ro->night, "Draw every frame at night");
  render->add_option("--frames", ro->frames, "How many frames")
      ->check(CLI::Range(1, 100000))
      ->capture_default_str();
  render->add_option("--start", ro->start, "Index of the first frame along the scenario")
      ->check(CLI::NonNegativeNumber);
  render->add_option("--out", ro->out, "Output directory")->required();
  auto bo = std::make_shared<BridgeCli>();
  sim->add_option("--scenario", bo->scenario, "Built-in scenario: highway or downtown")
      ->check(CLI::IsMember({"highway", "downtown"}))
      ->capture_default_str();
  sim->add_option("--weather", bo->weather,
                  "Weather for the whole run (default: the scenario's schedule)")
      ->check(CLI::IsMember(WeatherWords()));
  sim->add_option("--visibility", bo->visibility_m, "Visibility in metres, with --weather")
      ->check(CLI::Range(1.0, 100000.0));
  sim->add_flag("--night", bo->night, "Render the camera at night");
  sim->add_option("--driver-seed", bo->driver_seed,
                  "Which simulated driver works the wipers and lights (same seed, same signals)")
      ->capture_default_str();
  sim->add_option("--sumocfg", bo->sumocfg, "Your own SUMO config instead of a built-in scenario")
      ->check(CLI::ExistingFile);
  sim->add_option("--ego", bo->ego, "Id of the vehicle to drive (with --sumocfg)")
      ->capture_default_str();
  sim->add_option("--pub", bo->pub, "PUB endpoint for telemetry and frames")->capture_default_str();
  sim->add_option("--rep", bo->rep, "REP endpoint for commands")->capture_default_str();
  sim->add_option("--telemetry-hz", bo->telemetry_hz, "Telemetry per simulated second")
      ->check(CLI::Range(0.1, 100.0))
      ->capture_default_str();
  sim->add_option("--frame-hz", bo->frame_hz, "Camera frames per simulated second (0: none)")
      ->check(CLI::Range(0.0, 30.0))
      ->capture_default_str();
  sim->add_option("--pace", bo->pace, "Simulated seconds per wall second (0: as fast as possible)")
      ->check(CLI::Range(0.0, 1000.0))
      ->capture_default_str();
  sim->add_option("--duration", bo->duration_s,
                  "Stop after this many simulated seconds (0: run until Ctrl-C)")
      ->check(CLI::NonNegativeNumber);
  *run = [&g, ro, render, bo] {
    if (render->parsed()) return RunRender(g, *ro);
    return RunBridge(g, *bo);
  };
}

}  // namespace scadas::cli
