// scadas chat: type to the agent.
#include <unistd.h>

#include <functional>
#include <iostream>
#include <memory>

#include "cli_common.hpp"
#include "scadas/agent/agent.hpp"
#include "scadas/core/file_bytes.hpp"
#include "scadas/core/road_conditions.hpp"
#include "scadas/sim/sumo_vehicle.hpp"
#include "scadas/sim/virtual_vehicle.hpp"
#include "scadas/vision/local_scene_analyzer.hpp"
#include "session_printer.hpp"
#include "stop_signals.hpp"

namespace scadas::cli {
namespace {

struct ChatOptions {
  bool no_sim = false;
  std::string scenario = "downtown";
  std::string weather = "clear";
  double visibility_m = 0;  // 0: a typical value for the weather
  std::string traffic = "moderate";
  std::string frame;   // camera image analysed on turns that need vision
  bool truth = false;  // on the simulator: the renderer's ground truth instead of vision
  std::string pub = kDefaultTelemetryEndpoint;
  std::string rep = kDefaultCommandEndpoint;
};

// Chat attached to a running `scadas sim`: telemetry, scene and commands go
// through the bridge; the scene is the newest frame's ground truth.
// Reads lines from stdin until EOF or "quit", one turn each.
int ChatLoop(const GlobalOptions& g, Agent* agent, const std::string& where,
             const std::function<TurnInput(const std::string&)>& input) {
  const bool interactive = isatty(STDIN_FILENO) != 0;
  if (interactive && !g.json) {
    std::cout << "scadas chat (" << where << "). Type to the car; 'quit' to leave.\n";
  }
  StopAwareLines lines(STDIN_FILENO);
  std::string line;
  while (true) {
    if (interactive && !g.json) std::cout << "you> " << std::flush;
    if (!lines.Next(&line)) break;
    if (line == "quit" || line == "exit") break;
    if (line.find_first_not_of(" \t\r") == std::string::npos) continue;
    TurnInput in = input(line);
    // The reply appears sentence by sentence as the guard clears each one,
    // as on the page, on a terminal or not; --json prints the whole turn.
    bool said_any = false;
    if (!g.json) {
      if (!interactive) std::cout << "you>    " << line << "\n";
      in.on_sentence = [&said_any](const std::string& sentence) {
        std::cout << (said_any ? " " : "scadas> ") << sentence << std::flush;
        said_any = true;
      };
    }
    TurnTrace t = agent->RunTurn(in);
    if (g.json) {
      PrintTurn(t, true, std::cout);
    } else {
      std::cout << (said_any ? "" : "scadas> " + t.response) << "\n";
      if (!interactive) PrintTurnDetails(t, std::cout);
    }
    std::cout << std::flush;
  }
  if (StopRequested()) {
    if (interactive && !g.json) std::cout << "\n";
    std::cerr << "scadas chat: stopped by " << StopSignalName() << "\n";
  }
  return kExitOk;
}

// Attached to a bridge another process runs (`scadas sim`), the way
// openpilot's processes are joined by messages: telemetry and frames in,
// confirmed commands out. The scene comes from the camera through the vision
// module, or with --truth from the renderer's ground truth.
int RunChatOnSim(const GlobalOptions& g, const ChatOptions& o, ReasoningBackend backend) {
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
  for (int i = 0; i < 40 && !(*v)->LatestSceneTruth(); ++i) {  // a first frame
    if (WaitForStop(std::chrono::milliseconds(50))) break;
  }
  Result<std::unique_ptr<SceneMemory>> memory = OpenMemoryForAgent(g, "chat");
  if (!memory.ok()) return Fail(memory.status().message());
  Result<FleetReplication> fleet = StartFleetReplication(g, memory->get(), g.MemoryPath());
  if (!fleet.ok()) return Fail(fleet.status().message());
  AgentOptions options = g.AgentOptionsWith(memory->get());
  Agent agent(std::move(backend.modules), v->get(), backend.vision.get(), options);
  SumoVehicle* sumo = v->get();
  return ChatLoop(g, &agent, "attached to the simulator on " + o.pub, [&](const std::string& line) {
    return TurnInput{line, o.truth ? sumo->LatestSceneTruth() : std::nullopt, std::nullopt};
  });
}

int RunChat(const GlobalOptions& g, const ChatOptions& o) {
  // Ctrl-C / SIGTERM end the conversation as EOF does (exit 0), even while
  // waiting for a line or attached to a bridge.
  InstallStopSignals();
  Result<ReasoningBackend> backend = MakeReasoningBackend(g);
  if (!backend.ok()) return Fail(backend.status().message());
  if (!o.no_sim) return RunChatOnSim(g, o, std::move(*backend));
  Result<Telemetry> start = PresetTelemetry(o.scenario);
  if (!start.ok()) return Fail(start.status().message());
  SceneFacts scene;
  ParseWeather(o.weather, &scene.weather);
  ParseTraffic(o.traffic, &scene.traffic);
  scene.road_type = start->road_type;
  scene.light = Light::kDay;
  scene.visibility_m = o.visibility_m > 0 ? o.visibility_m : TypicalVisibilityM(scene.weather);

  // With --frame the scene comes from the camera image, not from the flags.
  std::optional<std::string> frame;
  if (!o.frame.empty()) {
    Result<std::string> bytes = ReadFileBytes(o.frame);
    if (!bytes.ok()) return Fail("--frame: " + bytes.status().message());
    frame = std::move(*bytes);
  }

  Result<std::unique_ptr<SceneMemory>> memory = OpenMemoryForAgent(g, "chat");
  if (!memory.ok()) return Fail(memory.status().message());
  Result<FleetReplication> fleet = StartFleetReplication(g, memory->get(), g.MemoryPath());
  if (!fleet.ok()) return Fail(fleet.status().message());
  // The car's wipers and lights as a driver works them in that weather.
  VirtualVehicleOptions car;
  if (scene.weather != Weather::kUnknown) car.weather = scene.weather;
  car.visibility_m = scene.visibility_m;
  VirtualVehicle vehicle(*start, car);
  AgentOptions options = g.AgentOptionsWith(memory->get());
  Agent agent(std::move(backend->modules), &vehicle, backend->vision.get(), options);
  bool first = true;
  return ChatLoop(
      g, &agent, o.scenario + ", " + o.weather + ", no simulator", [&](const std::string& line) {
        TurnInput in{line, first && !frame ? std::optional<SceneFacts>(scene) : std::nullopt,
                     frame};
        first = false;
        return in;
      });
}

}  // namespace

void RegisterChat(CLI::App& app, const GlobalOptions& g, Runner* run) {
  auto opts = std::make_shared<ChatOptions>();
  CLI::App* sub = app.add_subcommand("chat", "Type to the agent, one line a turn (stdin)");
  sub->add_flag("--no-sim", opts->no_sim, "Drive a virtual vehicle instead of the simulator");
  sub->add_option("--scenario", opts->scenario,
                  "Road preset: highway (65 mph) or downtown (35 mph)")
      ->check(CLI::IsMember({"highway", "downtown"}))
      ->capture_default_str();
  sub->add_option("--weather", opts->weather, "Weather of the virtual scene")
      ->check(CLI::IsMember(WeatherWords()))
      ->capture_default_str();
  sub->add_option("--visibility", opts->visibility_m,
                  "Visibility in metres (default: typical for the weather)")
      ->check(CLI::Range(1.0, 100000.0));
  sub->add_option("--traffic", opts->traffic, "Traffic of the virtual scene")
      ->check(CLI::IsMember({"light", "moderate", "heavy"}))
      ->capture_default_str();
  sub->add_option("--frame", opts->frame,
                  "Camera image the vision module analyses on every turn that needs it "
                  "(replaces --weather/--visibility/--traffic)");
  sub->add_flag(
      "--truth", opts->truth,
      "On the simulator: use the renderer's ground-truth scene instead of the vision module");
  sub->add_option("--pub", opts->pub, "The simulator bridge's telemetry endpoint")
      ->capture_default_str();
  sub->add_option("--rep", opts->rep, "The simulator bridge's command endpoint")
      ->capture_default_str();
  *run = [&g, opts] { return RunChat(g, *opts); };
}

}  // namespace scadas::cli
