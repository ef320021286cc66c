// scadas serve: the driver's browser page over HTTP + WebSocket, with the
// agent driving SUMO (--scenario) or a virtual vehicle (--no-sim).
#include <signal.h>

#include <atomic>
#include <chrono>
#include <cstdlib>
#include <iostream>
#include <memory>
#include <thread>

#include "cli_common.hpp"
#include "scadas/agent.hpp"
#include "scadas/server.hpp"
#include "scadas/sim_bridge.hpp"
#include "scadas/sumo_vehicle.hpp"

namespace scadas::cli {
namespace {

struct ServeOptions {
  std::string host = "127.0.0.1";
  int port = 8080;
  bool no_sim = false;
  std::string scenario = "highway";
  std::string weather;  // sim: the scenario's schedule when empty; virtual: clear
  double pace = 1;
  std::string token;
  std::vector<std::string> allow_origins;
};

std::atomic<bool> g_stop{false};
extern "C" void StopServe(int) { g_stop = true; }

double TypicalVisibility(Weather w) {
  switch (w) {
    case Weather::kFog:
      return 60;
    case Weather::kRain:
      return 300;
    default:
      return 1000;
  }
}

int RunServe(const GlobalOptions& g, const ServeOptions& o) {
  // Refused before anything starts (Server::Start checks it too).
  const bool loopback = o.host == "127.0.0.1" || o.host == "localhost" || o.host == "::1";
  if (!loopback && o.token.empty()) {
    return Fail("binding " + o.host +
                " (beyond this machine) needs a token: pass --token or set SCADAS_TOKEN");
  }
  Result<ReasoningBackend> backend = MakeReasoningBackend(g);
  if (!backend.ok()) return Fail(backend.status().message());
  Result<std::unique_ptr<SceneMemory>> memory = OpenMemoryForAgent(g, "serve");
  if (!memory.ok()) return Fail(memory.status().message());

  struct sigaction sa {};
  sa.sa_handler = StopServe;
  sigaction(SIGINT, &sa, nullptr);
  sigaction(SIGTERM, &sa, nullptr);

  std::unique_ptr<Vehicle> vehicle;
  SumoVehicle* sumo = nullptr;
  std::unique_ptr<SimBridge> bridge;
  std::thread bridge_loop;
  Status bridge_result;
  DriveSession session;
  std::optional<Weather> weather;
  if (!o.weather.empty()) {
    Weather w;
    if (!ParseWeather(o.weather, &w)) return Fail("unknown weather '" + o.weather + "'");
    weather = w;
  }
  auto stop_bridge = [&] {
    if (bridge) bridge->RequestStop();
    if (bridge_loop.joinable()) bridge_loop.join();
  };

  if (o.no_sim) {
    Result<Telemetry> start = PresetTelemetry(o.scenario == "highway" ? "highway" : "downtown");
    if (!start.ok()) return Fail(start.status().message());
    SceneFacts scene;
    scene.weather = weather.value_or(Weather::kClear);
    scene.road_type = start->road_type;
    scene.light = Light::kDay;
    scene.traffic = Traffic::kModerate;
    scene.visibility_m = TypicalVisibility(scene.weather);
    vehicle = std::make_unique<VirtualVehicle>(*start);
    session.make_input = [scene](const std::string& u) {
      return TurnInput{u, scene, std::nullopt};
    };
    session.info = {{"mode", "virtual"}, {"scenario", o.scenario}, {"camera", false}};
  } else {
    Result<int> pub_port = FreeLocalPort();
    Result<int> rep_port = FreeLocalPort();
    if (!pub_port.ok()) return Fail(pub_port.status().message());
    if (!rep_port.ok()) return Fail(rep_port.status().message());
    BridgeOptions b;
    b.scenario = o.scenario;
    b.weather = weather;
    b.pace = o.pace;
    b.frame_hz = 4;
    b.pub_endpoint = "tcp://127.0.0.1:" + std::to_string(*pub_port);
    b.rep_endpoint = "tcp://127.0.0.1:" + std::to_string(*rep_port);
    Result<std::unique_ptr<SimBridge>> started = SimBridge::Start(b);
    if (!started.ok()) {
      return Fail("the simulator did not start: " + started.status().message() +
                  " (run with --no-sim to use a virtual vehicle)");
    }
    bridge = std::move(*started);
    bridge_loop = std::thread([&] { bridge_result = bridge->Run(); });
    SumoVehicleOptions vo;
    vo.telemetry_endpoint = b.pub_endpoint;
    vo.command_endpoint = b.rep_endpoint;
    Result<std::unique_ptr<SumoVehicle>> connected = SumoVehicle::Connect(vo);
    if (!connected.ok()) {
      stop_bridge();
      return Fail(connected.status().message());
    }
    sumo = connected->get();
    vehicle = std::move(*connected);
    // The page is useful only once the ego drives.
    Result<Telemetry> first =
        sumo->WaitFor([](const Telemetry& t) { return t.valid && !t.edge.empty(); }, 60);
    if (!first.ok()) {
      stop_bridge();
      return Fail("the simulator sent no telemetry: " + first.status().message());
    }
    session.make_input = [sumo](const std::string& u) {
      TurnInput in;
      in.utterance = u;
      in.scene = sumo->LatestSceneTruth();  // what the renderer drew (no vision module needed)
      return in;
    };
    session.info = {{"mode", "sim"}, {"scenario", o.scenario}, {"camera", true}, {"pace", o.pace}};
  }

  AgentOptions ao;
  ao.units = g.ParsedUnits();
  ao.memory = memory->get();
  Agent agent(std::move(backend->modules), vehicle.get(), backend->vision.get(), ao);
  session.agent = &agent;
  session.vehicle = vehicle.get();
  session.memory = memory->get();
  session.info["backend"] = g.backend;
  session.info["units"] = g.units;

  ServerOptions so;
  so.host = o.host;
  so.port = o.port;
  so.token = o.token;
  so.allowed_origins = o.allow_origins;
  Result<std::unique_ptr<Server>> server = Server::Start(std::move(session), so);
  if (!server.ok()) {
    stop_bridge();
    return Fail(server.status().message());
  }
  std::cout << "scadas serve: listening on " << (*server)->url() << " ("
            << (o.no_sim ? "virtual vehicle" : "SUMO " + o.scenario) << "); Ctrl-C to stop"
            << std::endl;
  while (!g_stop) std::this_thread::sleep_for(std::chrono::milliseconds(100));
  std::cerr << "scadas serve: stopping\n";
  (*server)->Stop();
  server->reset();
  stop_bridge();
  if (!bridge_result.ok())
    std::cerr << "scadas serve: the simulator ended: " << bridge_result.message() << "\n";
  return kExitOk;
}

}  // namespace

void RegisterServe(CLI::App& app, const GlobalOptions& g, Runner* run) {
  auto o = std::make_shared<ServeOptions>();
  CLI::App* sub = app.add_subcommand(
      "serve", "Serve the driver's browser page (voice, camera, dialogue) over HTTP + WebSocket");
  sub->add_option("--host", o->host, "Address to bind (beyond 127.0.0.1 a --token is required)")
      ->capture_default_str();
  sub->add_option("--port", o->port, "Port (0: any free port; the URL is printed)")
      ->check(CLI::Range(0, 65535))
      ->capture_default_str();
  sub->add_flag("--no-sim", o->no_sim, "Drive a virtual vehicle instead of the SUMO simulator");
  sub->add_option("--scenario", o->scenario,
                  "Road: highway or downtown (SUMO scenario, or the virtual preset)")
      ->check(CLI::IsMember({"highway", "downtown"}))
      ->capture_default_str();
  sub->add_option("--weather", o->weather,
                  "Weather for the whole run (sim default: the scenario's schedule)")
      ->check(CLI::IsMember({"clear", "rain", "fog"}));
  sub->add_option("--pace", o->pace, "Simulated seconds per wall second")
      ->check(CLI::Range(0.1, 100.0))
      ->capture_default_str();
  sub->add_option("--token", o->token, "Require this token on the API and WebSocket")
      ->envname("SCADAS_TOKEN");
  sub->add_option("--allow-origin", o->allow_origins,
                  "Another origin allowed to connect (repeatable)");
  *run = [&g, o] { return RunServe(g, *o); };
}

}  // namespace scadas::cli
