// `scadas sim` runs the bridge alone: the built-in scenarios and a user's own SUMO config.
#include <gtest/gtest.h>
#include <sys/wait.h>

#include <array>
#include <cstdio>
#include <filesystem>
#include <memory>
#include <nlohmann/json.hpp>
#include <string>
#include <thread>

#include "scadas/core/realdata.hpp"
#include "scadas/sim/sim_bridge.hpp"

namespace scadas {
namespace {

// Runs the command, returns {exit code, stdout}.
std::pair<int, std::string> RunCommand(const std::string& cmd) {
  std::string out;
  FILE* p = popen(cmd.c_str(), "r");
  if (!p) return {-1, ""};
  std::array<char, 4096> buf;
  while (size_t n = fread(buf.data(), 1, buf.size(), p)) out.append(buf.data(), n);
  int rc = pclose(p);
  return {WIFEXITED(rc) ? WEXITSTATUS(rc) : -1, out};
}

std::string Ports() {
  return " --pub tcp://127.0.0.1:" + std::to_string(*FreeLocalPort()) +
         " --rep tcp://127.0.0.1:" + std::to_string(*FreeLocalPort());
}

TEST(SimCli, RunsEachBuiltInScenarioInSumo) {
  for (const char* s : {"highway", "downtown"}) {
    auto [rc, out] = RunCommand(std::string(SCADAS_BINARY) + " sim --scenario " + s +
                                " --duration 90 --pace 0 --json" + Ports() + " 2>/dev/null");
    ASSERT_EQ(rc, 0) << s << ": " << out;
    nlohmann::json j = nlohmann::json::parse(out);
    EXPECT_TRUE(j["ok"]) << s;
    EXPECT_NEAR(j["sim_s"].get<double>(), 90, 0.2) << s;
    EXPECT_GT(j["frames"].get<int>(), 50) << s;      // the ego drove for a minute
    EXPECT_GT(j["telemetry"].get<int>(), 400) << s;  // counted from the ego's entry (10 Hz)
  }
}

TEST(SimCli, DrivesAUsersOwnSumoConfig) {
  std::optional<std::filesystem::path> dir = RealDataDir();
  if (!dir) GTEST_SKIP() << kNoRealData;
  const std::string cfg = (*dir / "sumo" / "circles_official" / "circles.sumocfg").string();
  if (!std::filesystem::exists(cfg)) GTEST_SKIP() << cfg << " is not on this machine";
  auto [rc, out] =
      RunCommand(std::string(SCADAS_BINARY) + " sim --sumocfg " + cfg +
                 " --ego carflow.0 --duration 60 --pace 0 --json" + Ports() + " 2>/dev/null");
  ASSERT_EQ(rc, 0) << out;
  nlohmann::json j = nlohmann::json::parse(out);
  EXPECT_TRUE(j["ok"]);
  EXPECT_GT(j["frames"].get<int>(), 20);
}

TEST(ChatCli, AttachesToARunningBridgeAndItsSetSpeedShowsNextTurn) {
  BridgeOptions b;
  b.scenario = "highway";
  b.pace = 5;
  b.pub_endpoint = "tcp://127.0.0.1:" + std::to_string(*FreeLocalPort());
  b.rep_endpoint = "tcp://127.0.0.1:" + std::to_string(*FreeLocalPort());
  std::unique_ptr<SimBridge> bridge = SimBridge::Start(b).value();
  std::thread loop([&] { bridge->Run(); });
  auto [rc, out] = RunCommand(
      "printf 'set the speed to 50\\nyes\\nwhat is my set speed\\nwhat do you see ahead\\n' | " +
      std::string(SCADAS_BINARY) + " chat --pub " + b.pub_endpoint + " --rep " + b.rep_endpoint +
      " 2>&1");
  bridge->RequestStop();
  loop.join();
  EXPECT_EQ(rc, 0) << out;
  EXPECT_NE(out.find("set_speed {\"speed\":50} ok"), std::string::npos) << out;
  EXPECT_NE(out.find("Your set speed is 50 MPH"), std::string::npos) << out;
  EXPECT_NE(out.find("highway"), std::string::npos) << out;
}

TEST(ChatCli, WithoutABridgeSaysHowToStartOne) {
  auto [rc, out] =
      RunCommand("echo hi | " + std::string(SCADAS_BINARY) + " chat" + Ports() + " 2>&1");
  EXPECT_EQ(rc, 2);
  EXPECT_NE(out.find("scadas sim"), std::string::npos) << out;
}

TEST(SimCli, MissingConfigIsBadInput) {
  auto [rc, out] = RunCommand(std::string(SCADAS_BINARY) + " sim --sumocfg /nonexistent.sumocfg" +
                              Ports() + " 2>&1");
  EXPECT_EQ(rc, 2);
  EXPECT_NE(out.find("scadas: error:"), std::string::npos) << out;
}

}  // namespace
}  // namespace scadas
