// scadas serve: the driver's browser page over HTTP + WebSocket, with the
// agent driving SUMO (--scenario) or a virtual vehicle (--no-sim); and
// `scadas serve bench`, the load test of it on loopback.
#include <stdlib.h>

#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <iostream>
#include <memory>
#include <nlohmann/json.hpp>
#include <thread>

#include "cli_common.hpp"
#include "scadas/agent/agent.hpp"
#include "scadas/core/road_conditions.hpp"
#include "scadas/server/server.hpp"
#include "scadas/sim/sim_bridge.hpp"
#include "scadas/sim/sumo_vehicle.hpp"
#include "scadas/sim/virtual_vehicle.hpp"
#include "scadas/speech/pocketsphinx_recognizer.hpp"
#include "scadas/speech/speech_synthesizer.hpp"
#include "stop_signals.hpp"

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
  bool truth = false;              // sim: the renderer's ground truth instead of the vision module
  std::string speech = "onboard";  // the replies' voice: espeak-ng here, or the browser's
};

struct BenchOptions {
  int clients = 50;
  double seconds = 30;
  long turns = 1'000'000;  // per client
  std::string scenario = "downtown";
};

// The car `serve --no-sim` and `serve bench` drive: the scenario's preset
// telemetry, and scene facts for the weather instead of a camera.
struct VirtualCar {
  std::unique_ptr<Vehicle> vehicle;
  std::function<TurnInput(const std::string&)> make_input;
};

Result<VirtualCar> MakeVirtualCar(const std::string& scenario, std::optional<Weather> weather) {
  Result<Telemetry> start = PresetTelemetry(scenario == "highway" ? "highway" : "downtown");
  if (!start.ok()) return start.status();
  SceneFacts scene;
  scene.weather = weather.value_or(Weather::kClear);
  scene.road_type = start->road_type;
  scene.light = Light::kDay;
  scene.traffic = Traffic::kModerate;
  scene.visibility_m = TypicalVisibilityM(scene.weather);
  VirtualCar car;
  VirtualVehicleOptions signals;  // the wipers and lights as a driver works them in that weather
  signals.weather = scene.weather;
  signals.visibility_m = scene.visibility_m;
  car.vehicle = std::make_unique<VirtualVehicle>(*start, signals);
  car.make_input = [scene](const std::string& u) { return TurnInput{u, scene, std::nullopt}; };
  return car;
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
  Result<FleetReplication> fleet = StartFleetReplication(g, memory->get(), g.MemoryPath());
  if (!fleet.ok()) return Fail(fleet.status().message());

  InstallStopSignals();  // Ctrl-C / SIGTERM: close the pages and SUMO, exit 0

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
    Result<VirtualCar> car = MakeVirtualCar(o.scenario, weather);
    if (!car.ok()) return Fail(car.status().message());
    vehicle = std::move(car->vehicle);
    session.make_input = std::move(car->make_input);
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
    // The page is useful only once the ego drives (or we are told to stop).
    Result<Telemetry> first = sumo->WaitFor(
        [](const Telemetry& t) { return StopRequested() || (t.valid && !t.edge.empty()); }, 60);
    if (StopRequested()) {
      stop_bridge();
      std::cerr << "scadas serve: stopped by " << StopSignalName() << " before serving\n";
      return kExitOk;
    }
    if (!first.ok()) {
      stop_bridge();
      return Fail("the simulator sent no telemetry: " + first.status().message());
    }
    // As `scadas chat` on the simulator: the agent reads the camera frame the
    // page shows with the vision module (the memory may stand in for it on a
    // revisit); --truth hands it what the renderer drew instead.
    const bool truth = o.truth;
    session.make_input = [sumo, truth](const std::string& u) {
      TurnInput in;
      in.utterance = u;
      if (truth) in.scene = sumo->LatestSceneTruth();
      return in;
    };
    session.info = {{"mode", "sim"},
                    {"scenario", o.scenario},
                    {"camera", true},
                    {"pace", o.pace},
                    {"scene", o.truth ? "truth" : "vision"}};
  }

  // The voice on board: push-to-talk heard here, replies spoken here unless
  // --speech browser. Without the models the page still works by text.
  std::unique_ptr<SpeechRecognizer> recognizer;
  if (Result<std::unique_ptr<SpeechRecognizer>> r = MakePocketSphinxRecognizer(); r.ok()) {
    recognizer = std::move(*r);
  } else {
    std::cerr << "scadas serve: push-to-talk is off: " << r.status().message() << "\n";
  }
  std::unique_ptr<SpeechSynthesizer> synthesizer;
  if (o.speech == "onboard") {
    Result<std::unique_ptr<SpeechSynthesizer>> s = MakeEspeakSynthesizer();
    if (!s.ok()) return Fail(s.status().message() + " (or serve with --speech browser)");
    synthesizer = std::move(*s);
  }
  session.recognizer = recognizer.get();
  session.synthesizer = synthesizer.get();

  AgentOptions ao = g.AgentOptionsWith(memory->get());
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
  while (!WaitForStop(std::chrono::seconds(1))) {
  }
  std::cerr << "scadas serve: stopping (" << StopSignalName() << ")\n";
  (*server)->Stop();
  server->reset();
  stop_bridge();
  if (!bridge_result.ok())
    std::cerr << "scadas serve: the simulator ended: " << bridge_result.message() << "\n";
  std::cerr << "scadas serve: stopped\n";
  return kExitOk;
}

// An in-process server on 127.0.0.1 (any free port) with the virtual car and
// a scratch scene memory (removed afterwards; --no-memory: none), loaded by
// RunServerLoad. Exit 1 when any reply was an error or missing.
int RunBench(const GlobalOptions& g, const BenchOptions& o) {
  Result<ReasoningBackend> backend = MakeReasoningBackend(g);
  if (!backend.ok()) return Fail(backend.status().message());
  std::string dir = (std::filesystem::temp_directory_path() / "scadas-serve-bench-XXXXXX").string();
  if (mkdtemp(dir.data()) == nullptr) return Fail("cannot create a scratch directory in /tmp");
  struct RemoveAfter {
    std::string dir;
    ~RemoveAfter() {
      std::error_code ignored;
      std::filesystem::remove_all(dir, ignored);
    }
  } remove_after{dir};
  std::unique_ptr<SceneMemory> memory;
  if (!g.no_memory) {
    SceneMemoryOptions mo;
    mo.session = "serve bench";
    Result<std::unique_ptr<SceneMemory>> m = SceneMemory::Open(mo, dir + "/memory.db");
    if (!m.ok()) return Fail(m.status().message());
    memory = std::move(*m);
  }
  Result<VirtualCar> car = MakeVirtualCar(o.scenario, std::nullopt);
  if (!car.ok()) return Fail(car.status().message());
  AgentOptions ao = g.AgentOptionsWith(memory.get());
  Agent agent(std::move(backend->modules), car->vehicle.get(), backend->vision.get(), ao);
  DriveSession session;
  session.agent = &agent;
  session.vehicle = car->vehicle.get();
  session.memory = memory.get();
  session.make_input = std::move(car->make_input);
  session.info = {{"mode", "bench"}, {"scenario", o.scenario}};
  ServerOptions so;
  so.port = 0;
  Result<std::unique_ptr<Server>> server = Server::Start(std::move(session), so);
  if (!server.ok()) return Fail(server.status().message());
  ServerLoadOptions lo;
  lo.port = (*server)->port();
  lo.clients = o.clients;
  lo.seconds = o.seconds;
  lo.max_turns_per_client = o.turns;
  Result<ServerLoadResult> r = RunServerLoad(lo);
  (*server)->Stop();
  if (!r.ok()) return Fail(r.status().message());
  nlohmann::json j = ToJson(*r);
  j["memory"] = memory != nullptr;
  j["backend"] = g.backend;
  std::cout << (g.json ? j.dump() : j.dump(2)) << "\n";
  return r->errors == 0 && r->dropped == 0 ? kExitOk : 1;
}

}  // namespace

void RegisterServe(CLI::App& app, const GlobalOptions& g,
                   std::vector<std::pair<CLI::App*, Runner>>* runners) {
  auto o = std::make_shared<ServeOptions>();
  CLI::App* sub = app.add_subcommand(
      "serve", "Serve the driver's browser page (voice, camera, dialogue) over HTTP + WebSocket");
  sub->add_option("--host", o->host, "Address to bind (beyond 127.0.0.1 a --token is required)")
      ->capture_default_str();
  sub->add_option("--port", o->port, "Port (0: any free port; the URL is printed)")
      ->check(CLI::Range(0, 65535))
      ->capture_default_str();
  sub->add_flag("--no-sim", o->no_sim, "Drive a virtual vehicle instead of the SUMO simulator");
  sub->add_flag("--truth", o->truth,
                "On the simulator: use the renderer's ground-truth scene instead of the vision "
                "module");
  sub->add_option("--scenario", o->scenario,
                  "Road: highway or downtown (SUMO scenario, or the virtual preset)")
      ->check(CLI::IsMember({"highway", "downtown"}))
      ->capture_default_str();
  sub->add_option("--weather", o->weather,
                  "Weather for the whole run (sim default: the scenario's schedule)")
      ->check(CLI::IsMember(WeatherWords()));
  sub->add_option("--pace", o->pace, "Simulated seconds per wall second")
      ->check(CLI::Range(0.1, 100.0))
      ->capture_default_str();
  sub->add_option("--token", o->token, "Require this token on the API and WebSocket")
      ->envname("SCADAS_TOKEN");
  sub->add_option("--allow-origin", o->allow_origins,
                  "Another origin allowed to connect (repeatable)");
  sub->add_option("--speech", o->speech,
                  "Who speaks the replies: onboard (espeak-ng here; the page plays the audio) or "
                  "browser (the browser's own voices, when it has any)")
      ->check(CLI::IsMember({"onboard", "browser"}))
      ->capture_default_str();

  auto bench = std::make_shared<BenchOptions>();
  CLI::App* b = sub->add_subcommand(
      "bench",
      "Load test on loopback: N WebSocket pages sending turns to an in-process server "
      "(virtual car, scratch memory)");
  b->add_option("--clients", bench->clients, "WebSocket pages at once")
      ->check(CLI::Range(1, 1000))
      ->capture_default_str();
  b->add_option("--seconds", bench->seconds, "How long they send turns")
      ->check(CLI::Range(0.1, 3600.0))
      ->capture_default_str();
  b->add_option("--turns", bench->turns, "At most this many turns per page")
      ->check(CLI::Range(1L, 1'000'000L))
      ->capture_default_str();
  b->add_option("--scenario", bench->scenario, "Virtual car preset: highway or downtown")
      ->check(CLI::IsMember({"highway", "downtown"}))
      ->capture_default_str();
  // `serve bench` parses `serve` too: its runner has to be found first.
  runners->emplace_back(b, [&g, bench] { return RunBench(g, *bench); });
  runners->emplace_back(sub, [&g, o] { return RunServe(g, *o); });
}

}  // namespace scadas::cli
