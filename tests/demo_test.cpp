// The agent driving real SUMO through the bridge, and the demo end to end.
#include "scadas/demo/demo.hpp"

#include <fcntl.h>
#include <gtest/gtest.h>
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <thread>

#include "scadas/agent/agent.hpp"
#include "scadas/backends/local/local_modules.hpp"
#include "scadas/memory/scene_memory.hpp"
#include "scadas/sim/sim_bridge.hpp"
#include "scadas/sim/sumo_vehicle.hpp"
#include "scadas/vision/local_scene_analyzer.hpp"

extern char** environ;

namespace scadas {
namespace {

TEST(AgentOnSumo, ConfirmedSetSpeed40SettlesAndShowsInTheNextTurn) {
  BridgeOptions b;
  b.scenario = "highway";
  b.pace = 0;  // as fast as SUMO can; settling is measured in simulated time
  b.frame_hz = 0.5;
  b.pub_endpoint = "tcp://127.0.0.1:" + std::to_string(*FreeLocalPort());
  b.rep_endpoint = "tcp://127.0.0.1:" + std::to_string(*FreeLocalPort());
  Result<std::unique_ptr<SimBridge>> bridge = SimBridge::Start(b);
  ASSERT_TRUE(bridge.ok()) << bridge.status().ToString();
  std::thread loop([&] { (*bridge)->Run(); });
  SumoVehicleOptions vo;
  vo.telemetry_endpoint = b.pub_endpoint;
  vo.command_endpoint = b.rep_endpoint;
  std::unique_ptr<SumoVehicle> v = SumoVehicle::Connect(vo).value();
  ASSERT_TRUE(v->WaitFor([](const Telemetry& t) { return t.speed_mph > 50; }, 30).ok());
  Agent agent(MakeLocalModules(), v.get(), nullptr);
  TurnTrace ask = agent.RunTurn({"set the speed to 40", std::nullopt, std::nullopt});
  ASSERT_TRUE(ask.proposal.has_value()) << ask.response;
  EXPECT_FALSE(ask.command.has_value());  // nothing moves before the driver confirms
  TurnTrace yes = agent.RunTurn({"yes", std::nullopt, std::nullopt});
  ASSERT_TRUE(yes.command.has_value()) << yes.response;
  EXPECT_TRUE(yes.command->ok) << yes.command->error;
  EXPECT_NE(yes.response.find("40"), std::string::npos) << yes.response;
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
  TurnTrace status = agent.RunTurn({"what is my set speed", std::nullopt, std::nullopt});
  ASSERT_TRUE(status.telemetry.set_speed_mph.has_value());
  EXPECT_NEAR(*status.telemetry.set_speed_mph, 40, 0.01);
  EXPECT_NEAR(status.telemetry.speed_mph, 40, 2);
  EXPECT_NE(status.response.find("40"), std::string::npos) << status.response;
  (*bridge)->RequestStop();
  loop.join();
}

TEST(ClassifySettling, SettledLeaderLimitedAndStoppedAreTold) {
  // Reaches 40 from 62: settled, whatever is ahead.
  SettleOutcome a =
      ClassifySettling({{0, 62, {}, {}}, {10, 45, {}, {}}, {20, 40.3, 30.0, 35.0}}, 40);
  EXPECT_TRUE(a.settled);
  EXPECT_FALSE(a.leader_limited);
  EXPECT_DOUBLE_EQ(a.reached_mph, 40.3);
  // Wants 65, stuck at 52 behind a 52 mph truck 25 m ahead.
  SettleOutcome b =
      ClassifySettling({{0, 50, {}, {}}, {10, 52, 25.0, 52.0}, {30, 51.6, 24.0, 52.0}}, 65);
  EXPECT_FALSE(b.settled);
  EXPECT_TRUE(b.leader_limited);
  EXPECT_DOUBLE_EQ(b.reached_mph, 52);
  // Wants 35 downtown, stopped at a red light with nobody ahead: the best on the way up.
  SettleOutcome c = ClassifySettling({{0, 20, {}, {}}, {8, 31, {}, {}}, {30, 0, {}, {}}}, 35);
  EXPECT_FALSE(c.settled);
  EXPECT_FALSE(c.leader_limited);
  EXPECT_DOUBLE_EQ(c.reached_mph, 31);
  EXPECT_EQ(c.state, SettleState::kHeldBelow);  // stopped, not gaining
  // The bound came at 58.8 on the way to 65, the road clear: still accelerating, not "reached".
  SettleOutcome d = ClassifySettling({{0, 20, {}, {}}, {20, 52, {}, {}}, {29, 58.8, {}, {}}}, 65);
  EXPECT_EQ(d.state, SettleState::kAccelerating);
  EXPECT_DOUBLE_EQ(d.speed_mph, 58.8);
  // At 56.7 for the last 20 s with nobody in sight: held below, not "accelerating".
  SettleOutcome f = ClassifySettling(
      {{0, 20, {}, {}}, {8, 56.6, {}, {}}, {20, 56.8, {}, {}}, {30, 56.7, {}, {}}}, 65);
  EXPECT_EQ(f.state, SettleState::kHeldBelow);
  SettleOutcome e = ClassifySettling({{0, 65, {}, {}}, {12, 24, {}, {}}}, 20);
  EXPECT_EQ(e.state, SettleState::kBraking);
  EXPECT_EQ(b.state, SettleState::kLeaderLimited);
  EXPECT_EQ(a.state, SettleState::kReached);
  // The wait covers the ego's ACC (2.0 m/s^2) even at 1.5 m/s^2, with room for the last mph.
  EXPECT_GE(SettleBoundS(20, 65), (65 - 20) * 0.44704 / 1.5 + 5);
  EXPECT_GE(SettleBoundS(65, 20), SettleBoundS(20, 25));
}

TEST(Demo, OneHighwayLapAcknowledgesEveryCommandAndReachesTheSetSpeeds) {
  DemoOptions o;
  o.scenario = "highway";
  o.laps = 1;
  o.pace = 60;
  std::ostringstream dialogue, progress;
  Result<DemoSummary> s = RunDemo(o, dialogue, progress);
  ASSERT_TRUE(s.ok()) << s.status().ToString();
  EXPECT_TRUE(s->error.empty()) << s->error << "\n" << progress.str();
  EXPECT_EQ(s->laps, 1);
  EXPECT_GE(s->turns, 5);
  ASSERT_FALSE(s->commands.empty());
  for (const DemoCommand& c : s->commands) {
    EXPECT_TRUE(c.ok) << c.error;
    if (c.call.name == "set_speed") {
      // Waited for, before the next place: reached within 1 mph (or held back
      // by a slower leader, as a real ACC is), never left on the way.
      ASSERT_TRUE(c.settle.has_value());
      ASSERT_TRUE(c.reached_mph.has_value()) << SettleWords(c);
      if (!c.leader_limited) {
        EXPECT_EQ(*c.settle, SettleState::kReached) << SettleWords(c);
        EXPECT_NEAR(*c.reached_mph, c.call.arguments["speed"].get<double>(), 1);
      }
    }
  }
  ASSERT_EQ(s->revisits.size(), 2u);
  EXPECT_EQ(s->revisits[1].weather, "fog");  // the schedule's foggy segment
  nlohmann::json j = *s;
  for (const char* k :
       {"scenario", "laps", "turns", "commands", "revisits", "max_revisit_spread_mph"}) {
    EXPECT_TRUE(j.contains(k)) << k;
  }
  EXPECT_TRUE(j["commands"][0].contains("reached_mph"));
  EXPECT_TRUE(j["commands"][0].contains("leader_limited"));
  EXPECT_GE(s->set_speeds, 2);  // 65 on the clear stretch, the driver's 20 in the fog
  EXPECT_EQ(j["set_speeds"], s->set_speeds);
  EXPECT_TRUE(j["commands"][0].contains("settle"));
  EXPECT_NE(dialogue.str().find("you>"), std::string::npos);
}

TEST(Demo, WithVisionTheAgentReadsTheRenderedFramesAndStillActsOnlyOnConfirmation) {
  std::unique_ptr<SceneAnalyzer> vision = MakeLocalSceneAnalyzer();
  DemoOptions o;
  o.scenario = "highway";
  o.laps = 1;
  o.pace = 60;
  o.vision = vision.get();
  std::ostringstream dialogue, progress;
  Result<DemoSummary> s = RunDemo(o, dialogue, progress);
  ASSERT_TRUE(s.ok()) << s.status().ToString();
  EXPECT_TRUE(s->error.empty()) << s->error << "\n" << progress.str();
  EXPECT_GE(s->scene_sources["vision"], 2) << dialogue.str();
  EXPECT_EQ(s->scene_sources.count("truth"), 0u);
  ASSERT_FALSE(s->commands.empty());
  for (const DemoCommand& c : s->commands) EXPECT_TRUE(c.ok) << c.error;
  // Vision saw the schedule's fog bank as fog.
  ASSERT_EQ(s->revisits.size(), 2u);
  EXPECT_EQ(s->revisits[1].weather, "fog") << dialogue.str();
  nlohmann::json j = *s;
  EXPECT_TRUE(j["scene_sources"].contains("vision"));
}

// Snow through the whole loop on the real SUMO: the renderer draws it, the
// analyser reads it, the car's thermometer (-3 C) lets the belief plan for
// it, the guard lets a snow-covered road's slow speed through, and the car
// reaches it: half the 65 mph limit, lap after lap.
TEST(Demo, InSnowTheAgentSeesItAndProposesHalfTheLimitEveryLap) {
  std::unique_ptr<SceneAnalyzer> vision = MakeLocalSceneAnalyzer();
  DemoOptions o;
  o.scenario = "highway";
  o.laps = 2;
  o.pace = 60;
  o.weather = Weather::kSnow;
  o.vision = vision.get();
  std::ostringstream dialogue, progress;
  Result<DemoSummary> s = RunDemo(o, dialogue, progress);
  ASSERT_TRUE(s.ok()) << s.status().ToString();
  EXPECT_TRUE(s->error.empty()) << s->error << "\n" << progress.str();
  EXPECT_EQ(s->recommendations, 4) << dialogue.str();
  EXPECT_EQ(s->max_over_truth_mph, 0) << dialogue.str();
  for (const DemoRevisit& r : s->revisits) {
    EXPECT_EQ(r.weather, "snow") << dialogue.str();
    for (double mph : r.recommended_mph) EXPECT_EQ(mph, 30) << dialogue.str();
  }
  EXPECT_GE(s->set_speeds_reached, 1) << dialogue.str();
  EXPECT_NE(dialogue.str().find("snow covers the road"), std::string::npos) << dialogue.str();
}

TEST(Demo, WithMemoryTheDriversLapOneChoiceIsWhatLaterLapsPropose) {
  std::filesystem::path dir =
      std::filesystem::temp_directory_path() / ("scadas_demo_mem_" + std::to_string(::getpid()));
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  auto memory = SceneMemory::Open(SceneMemoryOptions{}, (dir / "m.db").string());
  ASSERT_TRUE(memory.ok()) << memory.status().ToString();
  DemoOptions o;
  o.scenario = "highway";
  o.laps = 2;
  o.pace = 60;
  o.memory = memory->get();
  std::ostringstream dialogue, progress;
  Result<DemoSummary> s = RunDemo(o, dialogue, progress);
  ASSERT_TRUE(s.ok()) << s.status().ToString();
  EXPECT_TRUE(s->error.empty()) << s->error << "\n" << progress.str();
  // In fog the driver changed lap 1's proposal ("make it 20 instead"): lap 2
  // proposes the driver's value and says why.
  ASSERT_EQ(s->revisits.size(), 2u);
  const DemoRevisit& fog = s->revisits[1];
  ASSERT_EQ(fog.recommended_mph.size(), 2u);
  EXPECT_NE(fog.recommended_mph[0], 20);
  EXPECT_EQ(fog.recommended_mph[1], 20);
  EXPECT_NE(dialogue.str().find("Last time here in fog you chose 20 MPH"), std::string::npos);
  EXPECT_EQ(s->max_revisit_spread_mph, 0);
  memory->reset();
  std::filesystem::remove_all(dir);
}

// Runs `scadas demo`, kills its sumo once the drive is under way.
TEST(DemoCli, KilledSumoEndsTheDemoWithAClearErrorAndNoActuation) {
  std::filesystem::path dir =
      std::filesystem::temp_directory_path() / ("scadas_demo_kill_" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  std::string out = (dir / "out.json").string(), err = (dir / "err.txt").string();
  posix_spawn_file_actions_t fa;
  posix_spawn_file_actions_init(&fa);
  posix_spawn_file_actions_addopen(&fa, 1, out.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
  posix_spawn_file_actions_addopen(&fa, 2, err.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
  std::vector<std::string> args{SCADAS_BINARY, "demo",   "--scenario", "highway", "--laps",
                                "3",           "--pace", "20",         "--json"};
  std::vector<char*> argv;
  for (auto& a : args) argv.push_back(a.data());
  argv.push_back(nullptr);
  pid_t pid = -1;
  ASSERT_EQ(posix_spawn(&pid, SCADAS_BINARY, &fa, nullptr, argv.data(), environ), 0);
  posix_spawn_file_actions_destroy(&fa);
  // Wait for the first place of lap 1, then kill the demo's own sumo child.
  auto read = [](const std::string& p) {
    std::ifstream in(p);
    std::stringstream ss;
    ss << in.rdbuf();
    return ss.str();
  };
  for (int i = 0; i < 300 && read(err).find("[lap 1/3]") == std::string::npos; ++i) {
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
  }
  ASSERT_NE(read(err).find("[lap 1/3]"), std::string::npos) << read(err);
  pid_t sumo = -1;
  for (const auto& e : std::filesystem::directory_iterator("/proc")) {
    std::ifstream stat(e.path() / "stat");
    std::string pid_s, comm, state;
    long ppid = 0;
    if (stat >> pid_s >> comm >> state >> ppid && ppid == pid && comm == "(sumo)") {
      sumo = static_cast<pid_t>(std::stol(pid_s));
    }
  }
  ASSERT_GT(sumo, 0);
  ::kill(sumo, SIGKILL);
  int status = 0;
  ASSERT_EQ(waitpid(pid, &status, 0), pid);
  ASSERT_TRUE(WIFEXITED(status));
  EXPECT_EQ(WEXITSTATUS(status), 1);
  std::string e = read(err);
  EXPECT_NE(e.find("scadas demo: error:"), std::string::npos) << e;
  EXPECT_NE(e.find("SUMO is not reachable"), std::string::npos) << e;
  EXPECT_NE(e.find("can't"), std::string::npos) << e;  // the agent said so to the driver
  nlohmann::json j = nlohmann::json::parse(read(out));
  EXPECT_TRUE(j.contains("error"));
  for (const auto& c : j["commands"]) {
    // Whatever was acknowledged before the crash stays recorded; nothing after.
    if (!c["ok"].get<bool>()) {
      EXPECT_NE(c["error"].get<std::string>().find("not reachable"), std::string::npos);
    }
  }
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace scadas
