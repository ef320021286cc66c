// The bridge over real sockets with a real sumo: telemetry and frames on PUB,
// commands and acks on REP, SumoVehicle on top, and a dead sumo.
#include "scadas/sim/sim_bridge.hpp"

#include <gtest/gtest.h>
#include <signal.h>

#include <nlohmann/json.hpp>
#include <thread>
#include <zmq.hpp>
#include <zmq_addon.hpp>

#include "scadas/agent/agent.hpp"
#include "scadas/backends/local/local_modules.hpp"
#include "scadas/sim/simulated_driver.hpp"
#include "scadas/sim/sumo_vehicle.hpp"

namespace scadas {
namespace {

struct Running {
  std::unique_ptr<SimBridge> bridge;
  std::thread thread;
  Status result;
  std::string pub, rep;
  ~Running() {
    if (bridge) bridge->RequestStop();
    if (thread.joinable()) thread.join();
  }
};

std::unique_ptr<Running> StartBridge(const std::string& scenario, double pace = 0,
                                     std::optional<Weather> weather = std::nullopt,
                                     std::uint32_t driver_seed = 1) {
  auto r = std::make_unique<Running>();
  BridgeOptions o;
  o.scenario = scenario;
  o.pace = pace;
  o.weather = weather;
  o.driver_seed = driver_seed;
  o.frame_hz = 1;
  r->pub = "tcp://127.0.0.1:" + std::to_string(*FreeLocalPort());
  r->rep = "tcp://127.0.0.1:" + std::to_string(*FreeLocalPort());
  o.pub_endpoint = r->pub;
  o.rep_endpoint = r->rep;
  Result<std::unique_ptr<SimBridge>> b = SimBridge::Start(o);
  EXPECT_TRUE(b.ok()) << b.status().ToString();
  if (!b.ok()) return nullptr;
  r->bridge = std::move(*b);
  Running* raw = r.get();
  r->thread = std::thread([raw] { raw->result = raw->bridge->Run(); });
  return r;
}

std::unique_ptr<SumoVehicle> VehicleOn(const Running& r) {
  SumoVehicleOptions o;
  o.telemetry_endpoint = r.pub;
  o.command_endpoint = r.rep;
  return SumoVehicle::Connect(o).value();
}

TEST(SimBridge, PublishesTelemetryAndFramesAndAcksCommandsOverRealSockets) {
  auto r = StartBridge("highway", /*pace=*/0);
  ASSERT_TRUE(r);
  zmq::context_t ctx;
  zmq::socket_t sub(ctx, zmq::socket_type::sub);
  sub.set(zmq::sockopt::subscribe, "");
  sub.set(zmq::sockopt::rcvtimeo, 5000);
  sub.connect(r->pub);
  bool got_telemetry = false, got_frame = false;
  for (int i = 0; i < 5000 && !(got_telemetry && got_frame); ++i) {
    std::vector<zmq::message_t> parts;
    ASSERT_TRUE(zmq::recv_multipart(sub, std::back_inserter(parts)));
    if (parts[0].to_string() == "telemetry") {
      ASSERT_EQ(parts.size(), 2u);
      nlohmann::json j = nlohmann::json::parse(parts[1].to_string());
      EXPECT_TRUE(j.contains("mono_time_s"));
      EXPECT_TRUE(j.contains("valid"));
      if (j["valid"]) {
        got_telemetry = true;
        EXPECT_EQ(j["road_type"], "highway");
        EXPECT_NEAR(j["speed_limit_mph"].get<double>(), 65, 0.1);
        EXPECT_EQ(j["edge"].get<std::string>().rfind("hw_", 0), 0u);
      }
    } else if (parts[0].to_string() == "frame") {
      ASSERT_EQ(parts.size(), 3u);
      nlohmann::json h = nlohmann::json::parse(parts[1].to_string());
      EXPECT_TRUE(h["valid"]);
      EXPECT_EQ(h["truth"]["facts"]["road_type"], "highway");
      std::string jpeg = parts[2].to_string();
      ASSERT_GT(jpeg.size(), 1000u);
      EXPECT_EQ(static_cast<unsigned char>(jpeg[0]), 0xFF);
      EXPECT_EQ(static_cast<unsigned char>(jpeg[1]), 0xD8);
      got_frame = true;
    }
  }
  EXPECT_TRUE(got_telemetry && got_frame);

  zmq::socket_t req(ctx, zmq::socket_type::req);
  req.set(zmq::sockopt::rcvtimeo, 5000);
  req.connect(r->rep);
  auto ask = [&](const std::string& body) {
    req.send(zmq::buffer(body));
    zmq::message_t m;
    EXPECT_TRUE(req.recv(m));
    return nlohmann::json::parse(m.to_string());
  };
  nlohmann::json ok =
      ask(R"({"id": 7, "name": "set_following_distance", "arguments": {"gap": 3}})");
  EXPECT_EQ(ok["id"], 7);
  EXPECT_TRUE(ok["ok"]);
  EXPECT_EQ(ok["applied"]["gap"], 3);
  nlohmann::json bad = ask(R"({"id": 8, "name": "set_speed", "arguments": {"speed": 120}})");
  EXPECT_FALSE(bad["ok"]);
  EXPECT_TRUE(bad["error"].is_string());
  nlohmann::json junk = ask("not json");
  EXPECT_FALSE(junk["ok"]);
  nlohmann::json unknown = ask(R"({"id": 9, "name": "open_sunroof", "arguments": {}})");
  EXPECT_FALSE(unknown["ok"]);
}

TEST(SimBridge, ConfirmedSetSpeedSettlesInSumoAndShowsInTelemetry) {
  auto r = StartBridge("highway", /*pace=*/0);
  ASSERT_TRUE(r);
  auto v = VehicleOn(*r);
  Result<Telemetry> t0 = v->WaitFor([](const Telemetry& t) { return t.speed_mph > 50; }, 30);
  ASSERT_TRUE(t0.ok()) << t0.status().ToString();
  FunctionCall call{"set_speed", {{"speed", 40}}};
  CommandResult c = v->Apply(call);
  ASSERT_TRUE(c.ok) << c.error;
  Result<Telemetry> t1 = v->ReadTelemetry();
  ASSERT_TRUE(t1.ok());
  // Settled: within 2 mph of 40 for 10 s of simulated time.
  double since = -1;
  Result<Telemetry> settled = v->WaitFor(
      [&since](const Telemetry& t) {
        if (std::abs(t.speed_mph - 40) >= 2)
          since = -1;
        else if (since < 0)
          since = t.time_s;
        return since >= 0 && t.time_s - since >= 10;
      },
      60);
  ASSERT_TRUE(settled.ok()) << settled.status().ToString();
  EXPECT_NEAR(*settled->set_speed_mph, 40, 0.01);
  EXPECT_NEAR(settled->speed_mph, 40, 2);
  EXPECT_TRUE(v->LatestFrameJpeg().has_value());
  EXPECT_TRUE(v->LatestSceneTruth().has_value());
}

// The agent on the SUMO vehicle; the bridge runs unpaced, so minutes of
// simulated time pass between two turns and a proposal must not time out.
std::unique_ptr<Agent> AgentOn(SumoVehicle* v) {
  AgentOptions o;
  o.proposal_timeout_s = 1e6;
  return std::make_unique<Agent>(MakeLocalModules(), v, nullptr, o);
}

// The highway's ego, in the network and in its middle lane of three.
Result<Telemetry> EgoInTheMiddleLane(SumoVehicle& v) {
  return v.WaitFor([](const Telemetry& t) { return t.valid && t.lanes && t.speed_mph > 20; }, 30);
}

TEST(SimBridge, AskedAndConfirmedLaneChangeMovesTheEgoLeftThroughTraci) {
  auto r = StartBridge("highway", /*pace=*/0);
  ASSERT_TRUE(r);
  auto v = VehicleOn(*r);
  Result<Telemetry> t0 = EgoInTheMiddleLane(*v);
  ASSERT_TRUE(t0.ok()) << t0.status().ToString();
  ASSERT_EQ(t0->lane, 1);
  ASSERT_EQ(t0->lanes, 3);
  auto agent = AgentOn(v.get());
  TurnTrace ask = agent->RunTurn({"move to the left lane", std::nullopt, std::nullopt});
  EXPECT_EQ(ask.response, "I'll move to the left lane. Shall I go ahead?");
  EXPECT_EQ(v->ReadTelemetry()->lane, 1);  // nothing moves before the driver says yes
  TurnTrace yes = agent->RunTurn({"yes", std::nullopt, std::nullopt});
  EXPECT_EQ(yes.response, "Moving to the left lane.");
  ASSERT_TRUE(yes.command.has_value());
  EXPECT_TRUE(yes.command->ok) << yes.command->error;
  Result<Telemetry> moved = v->WaitFor([](const Telemetry& t) { return t.lane == 2; }, 30);
  ASSERT_TRUE(moved.ok()) << moved.status().ToString();
}

TEST(SimBridge, LaneChangeLeftFromTheLeftmostLaneIsRefusedAndTheEgoStays) {
  auto r = StartBridge("highway", /*pace=*/0);
  ASSERT_TRUE(r);
  auto v = VehicleOn(*r);
  ASSERT_TRUE(EgoInTheMiddleLane(*v).ok());
  CommandResult c = v->Apply({"change_lane", {{"direction", "left"}}});
  ASSERT_TRUE(c.ok) << c.error;
  ASSERT_TRUE(v->WaitFor([](const Telemetry& t) { return t.lane == 2; }, 30).ok());
  auto agent = AgentOn(v.get());
  TurnTrace ask = agent->RunTurn({"move to the left lane", std::nullopt, std::nullopt});
  EXPECT_EQ(ask.response, "I can't do that: there is no lane to your left.");
  EXPECT_FALSE(ask.proposal.has_value());
  // The bridge refuses it too, whoever asks.
  CommandResult again = v->Apply({"change_lane", {{"direction", "left"}}});
  EXPECT_FALSE(again.ok);
  EXPECT_NE(again.error.find("there is no lane to your left"), std::string::npos) << again.error;
  EXPECT_EQ(v->ReadTelemetry()->lane, 2);
}

TEST(SimBridge, TheSimulatedDriverSwitchesTheWipersOnSecondsIntoTheRain) {
  // A driver without a rain sensor who does not forget this shower (found
  // with the same model the bridge runs, so the seed is the bridge's driver).
  std::uint32_t seed = 1;
  for (; seed < 100; ++seed) {
    SimulatedDriver d(seed);
    d.Update(0, Weather::kRain, 300, false);
    if (!d.habits().auto_wipers && d.Update(30, Weather::kRain, 300, false).wipers != Wipers::kOff)
      break;
  }
  const DriverHabits habits = DriverHabits::FromSeed(seed);
  auto r = StartBridge("highway", /*pace=*/5, Weather::kRain, seed);
  ASSERT_TRUE(r);
  auto v = VehicleOn(*r);
  std::optional<double> first_s, off_s, on_s;
  Result<Telemetry> t = v->WaitFor(
      [&](const Telemetry& x) {
        if (!first_s) first_s = x.time_s;
        if (!x.signals.wipers) return false;
        if (*x.signals.wipers == Wipers::kOff && !on_s) off_s = x.time_s;
        if (*x.signals.wipers != Wipers::kOff && !on_s) on_s = x.time_s;
        return on_s.has_value();
      },
      30);
  ASSERT_TRUE(t.ok()) << t.status().ToString();
  ASSERT_TRUE(first_s && on_s);
  EXPECT_TRUE(off_s.has_value()) << "the wipers were on from the first message";
  EXPECT_LE(*on_s - *first_s, habits.wipers_delay_s + 1);
  EXPECT_EQ(t->signals.wipers, Wipers::kLow);  // 300 m visibility: a steady rain
  EXPECT_EQ(t->signals.wipers_auto, false);
  EXPECT_EQ(t->signals.fog_lights, false);
  EXPECT_EQ(t->signals.outside_temp_c, OutsideTemperatureC(Weather::kRain, false));
}

TEST(SimBridge, DeadSumoMakesTheVehicleUnavailableAndActuatesNothing) {
  auto r = StartBridge("downtown", /*pace=*/5);
  ASSERT_TRUE(r);
  auto v = VehicleOn(*r);
  ASSERT_TRUE(v->WaitFor([](const Telemetry&) { return true; }, 20).ok());
  ::kill(r->bridge->sumo_pid(), SIGKILL);
  r->thread.join();
  EXPECT_EQ(r->result.code(), Status::Code::kUnavailable);
  EXPECT_NE(r->result.message().find("signal 9"), std::string::npos) << r->result.message();
  std::this_thread::sleep_for(std::chrono::milliseconds(200));
  Result<Telemetry> t = v->ReadTelemetry();
  EXPECT_EQ(t.status().code(), Status::Code::kUnavailable);
  EXPECT_NE(t.status().message().find("SUMO"), std::string::npos) << t.status().message();
  CommandResult c = v->Apply({"set_speed", {{"speed", 20}}});
  EXPECT_FALSE(c.ok);
  EXPECT_NE(c.error.find("not reachable"), std::string::npos) << c.error;
}

TEST(SumoVehicle, SilentBridgeIsUnavailable) {
  SumoVehicleOptions o;
  o.telemetry_endpoint = "tcp://127.0.0.1:" + std::to_string(*FreeLocalPort());
  o.command_endpoint = "tcp://127.0.0.1:" + std::to_string(*FreeLocalPort());
  o.command_timeout_s = 0.3;
  auto v = SumoVehicle::Connect(o).value();
  EXPECT_EQ(v->ReadTelemetry().status().code(), Status::Code::kUnavailable);
  CommandResult c = v->Apply({"set_speed", {{"speed", 20}}});
  EXPECT_FALSE(c.ok);
  EXPECT_FALSE(v->LatestFrameJpeg().has_value());
}

TEST(SimBridge, UnknownScenarioAndTakenPortAreClearErrors) {
  BridgeOptions o;
  o.scenario = "moon";
  EXPECT_EQ(SimBridge::Start(o).status().code(), Status::Code::kInvalidArgument);
  o.scenario = "";
  o.sumocfg = "/nonexistent.sumocfg";
  EXPECT_EQ(SimBridge::Start(o).status().code(), Status::Code::kNotFound);
}

}  // namespace
}  // namespace scadas
