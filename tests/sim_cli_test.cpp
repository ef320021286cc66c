// `scadas sim` runs the bridge alone: the built-in scenarios and a user's own SUMO config.
#include <gtest/gtest.h>
#include <sys/wait.h>

#include <array>
#include <cstdio>
#include <filesystem>
#include <memory>
#include <nlohmann/json.hpp>
#include <string>

#include "scadas/sim_bridge.hpp"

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
    EXPECT_GT(j["frames"].get<int>(), 50) << s;  // the ego drove for a minute
    EXPECT_GT(j["telemetry"].get<int>(), 800) << s;
  }
}

TEST(SimCli, DrivesAUsersOwnSumoConfig) {
  const std::string cfg = "/work/shared/realdata/sumo/circles_official/circles.sumocfg";
  if (!std::filesystem::exists(cfg)) GTEST_SKIP() << cfg << " is not on this machine";
  auto [rc, out] = RunCommand(std::string(SCADAS_BINARY) + " sim --sumocfg " + cfg +
                       " --ego carflow.0 --duration 60 --pace 0 --json" + Ports() + " 2>/dev/null");
  ASSERT_EQ(rc, 0) << out;
  nlohmann::json j = nlohmann::json::parse(out);
  EXPECT_TRUE(j["ok"]);
  EXPECT_GT(j["frames"].get<int>(), 20);
}

TEST(SimCli, MissingConfigIsBadInput) {
  auto [rc, out] = RunCommand(std::string(SCADAS_BINARY) + " sim --sumocfg /nonexistent.sumocfg" + Ports() +
                       " 2>&1");
  EXPECT_EQ(rc, 2);
  EXPECT_NE(out.find("scadas: error:"), std::string::npos) << out;
}

}  // namespace
}  // namespace scadas
