// scadas chat: type to the agent.
#include <unistd.h>

#include <iostream>
#include <memory>

#include "cli_common.hpp"
#include "scadas/agent.hpp"
#include "scadas/sumo_vehicle.hpp"
#include "session_printer.hpp"

namespace scadas::cli {
namespace {

struct ChatOptions {
  bool no_sim = false;
  std::string scenario = "downtown";
  std::string weather = "clear";
  double visibility_m = 0;  // 0: a typical value for the weather
  std::string traffic = "moderate";
  std::string pub = kDefaultTelemetryEndpoint;
  std::string rep = kDefaultCommandEndpoint;
};

// Chat attached to a running `scadas sim`: telemetry, scene and commands go
// through the bridge; the scene is the newest frame's ground truth.
int RunChatOnSim(const GlobalOptions& g, const ChatOptions& o) {
  SumoVehicleOptions vo;
  vo.telemetry_endpoint = o.pub;
  vo.command_endpoint = o.rep;
  Result<std::unique_ptr<SumoVehicle>> v = SumoVehicle::Connect(vo);
  if (!v.ok()) return Fail(v.status().message());
  Result<Telemetry> first = (*v)->WaitFor([](const Telemetry&) { return true; }, 3);
  if (!first.ok()) {
    return Fail("no simulator bridge answering on " + o.pub + " (" + first.status().message() +
                "); start `scadas sim` first, or use `scadas chat --no-sim`");
  }
  for (int i = 0; i < 40 && !(*v)->LatestSceneTruth(); ++i) usleep(50000);  // a first frame
  AgentOptions options;
  options.units = g.ParsedUnits();
  Agent agent(MakeLocalModules(), v->get(), nullptr, options);
  const bool interactive = isatty(STDIN_FILENO) != 0;
  if (interactive && !g.json) {
    std::cout << "scadas chat (attached to the simulator on " << o.pub
              << "). Type to the car; 'quit' to leave.\n";
  }
  std::string line;
  while (true) {
    if (interactive && !g.json) std::cout << "you> " << std::flush;
    if (!std::getline(std::cin, line)) break;
    if (line == "quit" || line == "exit") break;
    if (line.find_first_not_of(" \t\r") == std::string::npos) continue;
    TurnTrace t = agent.RunTurn({line, (*v)->LatestSceneTruth(), std::nullopt});
    if (interactive && !g.json) {
      std::cout << "scadas> " << t.response << "\n";
    } else {
      PrintTurn(t, g.json, std::cout);
    }
  }
  return kExitOk;
}

double TypicalVisibility(Weather w) {
  switch (w) {
    case Weather::kFog: return 60;
    case Weather::kRain: return 300;
    default: return 1000;
  }
}

int RunChat(const GlobalOptions& g, const ChatOptions& o) {
  if (int rc = CheckBackend(g); rc != kExitOk) return rc;
  if (!o.no_sim) return RunChatOnSim(g, o);
  Result<Telemetry> start = PresetTelemetry(o.scenario);
  if (!start.ok()) return Fail(start.status().message());
  SceneFacts scene;
  ParseWeather(o.weather, &scene.weather);
  ParseTraffic(o.traffic, &scene.traffic);
  scene.road_type = start->road_type;
  scene.light = Light::kDay;
  scene.visibility_m = o.visibility_m > 0 ? o.visibility_m : TypicalVisibility(scene.weather);

  VirtualVehicle vehicle(*start);
  AgentOptions options;
  options.units = g.ParsedUnits();
  Agent agent(MakeLocalModules(), &vehicle, nullptr, options);
  const bool interactive = isatty(STDIN_FILENO) != 0;
  if (interactive && !g.json) {
    std::cout << "scadas chat (" << o.scenario << ", " << o.weather << ", no simulator). "
              << "Type to the car; 'quit' to leave.\n";
  }
  std::string line;
  bool first = true;
  while (true) {
    if (interactive && !g.json) std::cout << "you> " << std::flush;
    if (!std::getline(std::cin, line)) break;
    if (line == "quit" || line == "exit") break;
    if (line.find_first_not_of(" \t\r") == std::string::npos) continue;
    TurnInput in{line, first ? std::optional<SceneFacts>(scene) : std::nullopt, std::nullopt};
    first = false;
    TurnTrace t = agent.RunTurn(in);
    if (interactive && !g.json) {
      std::cout << "scadas> " << t.response << "\n";
    } else {
      PrintTurn(t, g.json, std::cout);
    }
  }
  return kExitOk;
}

}  // namespace

void RegisterChat(CLI::App& app, const GlobalOptions& g, Runner* run) {
  auto opts = std::make_shared<ChatOptions>();
  CLI::App* sub = app.add_subcommand("chat", "Type to the agent, one line a turn (stdin)");
  sub->add_flag("--no-sim", opts->no_sim, "Drive a virtual vehicle instead of the simulator");
  sub->add_option("--scenario", opts->scenario, "Road preset: highway (65 mph) or downtown (35 mph)")
      ->check(CLI::IsMember({"highway", "downtown"}))
      ->capture_default_str();
  sub->add_option("--weather", opts->weather, "Weather of the virtual scene")
      ->check(CLI::IsMember({"clear", "rain", "fog"}))
      ->capture_default_str();
  sub->add_option("--visibility", opts->visibility_m, "Visibility in metres (default: typical for the weather)")
      ->check(CLI::Range(1.0, 100000.0));
  sub->add_option("--traffic", opts->traffic, "Traffic of the virtual scene")
      ->check(CLI::IsMember({"light", "moderate", "heavy"}))
      ->capture_default_str();
  sub->add_option("--pub", opts->pub, "The simulator bridge's telemetry endpoint")
      ->capture_default_str();
  sub->add_option("--rep", opts->rep, "The simulator bridge's command endpoint")
      ->capture_default_str();
  *run = [&g, opts] { return RunChat(g, *opts); };
}

}  // namespace scadas::cli
