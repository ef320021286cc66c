// scadas chat: type to the agent.
#include <unistd.h>

#include <iostream>
#include <memory>

#include "cli_common.hpp"
#include "scadas/agent.hpp"
#include "session_printer.hpp"

namespace scadas::cli {
namespace {

struct ChatOptions {
  bool no_sim = false;
  std::string scenario = "downtown";
  std::string weather = "clear";
  double visibility_m = 0;  // 0: a typical value for the weather
  std::string traffic = "moderate";
};

double TypicalVisibility(Weather w) {
  switch (w) {
    case Weather::kFog: return 60;
    case Weather::kRain: return 300;
    default: return 1000;
  }
}

int RunChat(const GlobalOptions& g, const ChatOptions& o) {
  if (int rc = CheckBackend(g); rc != kExitOk) return rc;
  if (!o.no_sim) {
    return Fail("the simulator bridge is not built yet; run `scadas chat --no-sim`");
  }
  Result<Telemetry> start = PresetTelemetry(o.scenario);
  if (!start.ok()) return Fail(start.status().message());
  SceneFacts scene;
  ParseWeather(o.weather, &scene.weather);
  ParseTraffic(o.traffic, &scene.traffic);
  scene.road_type = start->road_type;
  scene.light = Light::kDay;
  scene.visibility_m = o.visibility_m > 0 ? o.visibility_m : TypicalVisibility(scene.weather);

  Result<std::unique_ptr<SceneMemory>> memory = OpenMemoryForAgent(g, "chat");
  if (!memory.ok()) return Fail(memory.status().message());
  VirtualVehicle vehicle(*start);
  AgentOptions options;
  options.units = g.ParsedUnits();
  options.memory = memory->get();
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
  *run = [&g, opts] { return RunChat(g, *opts); };
}

}  // namespace scadas::cli
