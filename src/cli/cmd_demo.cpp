// scadas demo: SUMO, the bridge and the agent with a scripted driver.
#include <filesystem>
#include <iostream>
#include <memory>
#include <nlohmann/json.hpp>

#include "cli_common.hpp"
#include "scadas/core/road_conditions.hpp"
#include "scadas/demo/demo.hpp"
#include "scadas/memory/scene_memory.hpp"
#include "scadas/vision/local_scene_analyzer.hpp"
#include "stop_signals.hpp"

namespace scadas::cli {
namespace {

struct DemoCli {
  std::string scenario = "highway";
  int laps = 3;
  std::string weather;
  double pace = 30;
  double timeout_s = 110;
  bool vision = false;
  std::uint32_t driver_seed = 1;
};

int RunDemoCli(const GlobalOptions& g, const DemoCli& c) {
  if (g.backend != "local")
    return Fail("scadas demo drives the local backend only; use --backend local");
  DemoOptions o;
  o.scenario = c.scenario;
  o.laps = c.laps;
  o.pace = c.pace;
  o.timeout_s = c.timeout_s;
  o.driver_seed = c.driver_seed;
  o.units = g.ParsedUnits();
  o.reuse_remembered_views = !g.always_look;
  // Ctrl-C / SIGTERM end the drive at the next place: the summary of the laps
  // so far is printed, SUMO closed, exit 0.
  InstallStopSignals();
  o.stop = &StopFlag();
  // By default the agent is handed what the renderer drew, so the demo tells
  // the same story every run; --vision has it read the camera frames as
  // `scadas chat` does (vision's fog estimates wander, and with them, now
  // and then, the revisit rule's "same conditions").
  std::unique_ptr<SceneAnalyzer> vision;
  if (c.vision) {
    vision = MakeLocalSceneAnalyzer();
    o.vision = vision.get();
  }
  if (!c.weather.empty()) {
    Weather w;
    if (!ParseWeather(c.weather, &w)) return Fail("unknown weather '" + c.weather + "'");
    o.weather = w;
  }
  // The scene memory: --memory PATH as given, none with --no-memory, and by
  // default a fresh one for this run, so every demo tells the same story:
  // the driver's lap-1 choice at a place is what later laps propose.
  std::unique_ptr<SceneMemory> memory;
  FleetReplication fleet;
  std::string scratch;
  if (!g.no_memory) {
    std::string path = g.memory_path;
    if (path.empty()) {
      char dir[] = "/tmp/scadas-demo-XXXXXX";
      if (mkdtemp(dir) == nullptr)
        return Fail("cannot create a scratch folder for the demo's memory");
      scratch = dir;
      path = scratch + "/memory.db";
    }
    Result<std::unique_ptr<SceneMemory>> m = SceneMemory::Open(g.MemoryOptions(), path);
    if (!m.ok()) return Fail(m.status().message());
    memory = std::move(*m);
    o.memory = memory.get();
    // A scratch memory is a new car each run: `demo --fleet` runs a fleet.
    Result<FleetReplication> f = StartFleetReplication(g, memory.get(), path);
    if (!f.ok()) return Fail(f.status().message());
    fleet = std::move(*f);
  }
  // With --json the dialogue goes to stderr so stdout holds the one object.
  std::ostream& dialogue = g.json ? std::cerr : std::cout;
  Result<DemoSummary> s = RunDemo(o, dialogue, std::cerr);
  fleet = FleetReplication();  // flushed before the scratch file goes
  memory.reset();
  if (!scratch.empty()) std::filesystem::remove_all(scratch);
  if (!s.ok()) return Fail(s.status().message());
  if (s->stopped) std::cerr << "scadas demo: stopped by " << StopSignalName() << "\n";
  if (g.json) {
    std::cout << nlohmann::json(*s).dump() << "\n";
  } else {
    std::cout << "\nsummary: " << s->laps << " laps, " << s->turns << " turns, "
              << s->commands.size() << " commands in " << static_cast<int>(s->wall_s) << " s\n";
    for (const DemoCommand& d : s->commands) {
      std::cout << "  " << d.call.name << " " << d.call.arguments.dump() << ": "
                << (d.ok ? "acknowledged" : "failed: " + d.error);
      if (d.settle) std::cout << ", " << SettleWords(d);
      std::cout << "\n";
    }
    if (s->set_speeds > 0) {
      std::cout << "  set speeds reached: " << s->set_speeds_reached << " of " << s->set_speeds
                << "\n";
    }
    for (const DemoRevisit& r : s->revisits) {
      std::cout << "  " << r.place << " (" << r.weather << "): recommended";
      for (double v : r.recommended_mph) std::cout << " " << v;
      std::cout << " mph\n";
    }
    std::cout << "  max revisit spread: " << s->max_revisit_spread_mph << " mph\n";
    if (s->recommendations > 0) {
      std::cout << "  most over the policy on the true scene: " << s->max_over_truth_mph << " mph ("
                << s->recommendations << " recommendations)\n";
    }
  }
  if (!s->error.empty()) {
    std::cerr << "scadas demo: error: " << s->error << "\n";
    return 1;
  }
  for (const DemoCommand& d : s->commands) {
    if (!d.ok) {
      std::cerr << "scadas demo: error: a command was not acknowledged: " << d.error << "\n";
      return 1;
    }
  }
  return kExitOk;
}

}  // namespace

void RegisterDemo(CLI::App& app, const GlobalOptions& g, Runner* run) {
  auto c = std::make_shared<DemoCli>();
  CLI::App* sub = app.add_subcommand("demo",
                                     "Drive the repeated route in SUMO with a scripted driver and "
                                     "print the dialogue and a summary");
  sub->add_option("--scenario", c->scenario, "highway or downtown")
      ->check(CLI::IsMember({"highway", "downtown"}))
      ->capture_default_str();
  sub->add_option("--laps", c->laps, "Laps of the loop")
      ->check(CLI::Range(1, 50))
      ->capture_default_str();
  sub->add_option("--weather", c->weather,
                  "Weather for the whole run (default: the scenario's schedule)")
      ->check(CLI::IsMember(WeatherWords()));
  sub->add_option("--pace", c->pace, "Simulated seconds per wall second")
      ->check(CLI::Range(1.0, 1000.0))
      ->capture_default_str();
  sub->add_option("--timeout", c->timeout_s, "Give up after this many wall seconds")
      ->check(CLI::Range(5.0, 3600.0))
      ->capture_default_str();
  sub->add_option("--driver-seed", c->driver_seed,
                  "Which simulated driver works the wipers and lights (their habits, the "
                  "showers they forget the wipers in); the same seed, the same signals")
      ->capture_default_str();
  sub->add_flag("--vision", c->vision,
                "Read the scene from the camera frames with the vision module instead of taking "
                "the renderer's ground truth");
  *run = [&g, c] { return RunDemoCli(g, *c); };
}

}  // namespace scadas::cli
