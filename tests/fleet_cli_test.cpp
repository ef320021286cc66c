// `scadas fleet audit|stats` as an operator runs them: the URL from the
// environment, the password from a private file, and never on the screen.
#include <gtest/gtest.h>
#include <sys/stat.h>
#include <sys/wait.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <thread>

#include "fleet_fixture.hpp"
#include "scadas/fleet/fleet_replicator.hpp"
#include "scadas/fleet/in_memory_source.hpp"

namespace scadas {
namespace {

class FleetCliTest : public FleetDbTest {
 protected:
  void SetUp() override {
    StartFleet();
    if (IsSkipped() || HasFatalFailure()) return;
    CreateLogin("ops", "Ops-Secret-77", "scadas_fleet_operator");
    pw_file_ = pg_->socket_dir() + "/ops.pw";
    std::ofstream(pw_file_) << "Ops-Secret-77\n";
    chmod(pw_file_.c_str(), 0600);
    auto source = std::make_unique<InMemorySource>("carA");
    for (const char* d : {"d1", "d2", "d3", "d4", "d5"}) source->AppendTurn(d, "e12", 30);
    ReplicateAll(std::move(source));
  }
  // Runs scadas with SCADAS_FLEET_URL (no password) and the password file;
  // stdout and stderr together, and the exit code.
  std::string Run(const std::string& args, int* code, const std::string& url = "") {
    std::string cmd = "SCADAS_FLEET_URL='" + (url.empty() ? pg_->TcpUrl("ops", "") : url) +
                      "' SCADAS_FLEET_PASSWORD_FILE='" + pw_file_ + "' " + SCADAS_BINARY + " " +
                      args + " 2>&1";
    FILE* p = popen(cmd.c_str(), "r");
    std::string out;
    char buf[4096];
    for (size_t n; (n = fread(buf, 1, sizeof buf, p)) > 0;) out.append(buf, n);
    int status = pclose(p);
    *code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
    return out;
  }
  std::string pw_file_;
};

TEST_F(FleetCliTest, StatsAndAuditAsJson) {
  int code = -1;
  std::string stats = Run("fleet stats --json", &code);
  ASSERT_EQ(code, 0) << stats;
  auto s = nlohmann::json::parse(stats);
  EXPECT_EQ(s["decisions"], 5);
  EXPECT_EQ(s["drivers"], 5);
  EXPECT_EQ(s["vehicles"], 1);
  std::string audit = Run("fleet audit --place e12@130 --weather fog --json", &code);
  ASSERT_EQ(code, 0) << audit;
  auto a = nlohmann::json::parse(audit);
  ASSERT_EQ(a["conditions"].size(), 1u);
  EXPECT_EQ(a["conditions"][0]["drivers"], 5);
  EXPECT_EQ(a["conditions"][0]["median_mph"], 30.0);
  EXPECT_EQ(a["conditions"][0]["histogram"][0]["mph"], 30);
}

TEST_F(FleetCliTest, AuditTextSaysWhatDriversChose) {
  int code = -1;
  std::string out = Run("fleet audit --place e12@130 --weather fog", &code);
  ASSERT_EQ(code, 0) << out;
  EXPECT_NE(out.find("5 drivers, median 30 mph"), std::string::npos) << out;
}

TEST_F(FleetCliTest, PasswordNeverPrintedOnFailure) {
  int code = -1;
  std::string out = Run("fleet stats", &code, pg_->TcpUrl("ops", "Typed-In-URL-99", "no_such_db"));
  EXPECT_EQ(code, 2);
  EXPECT_NE(out.find("no_such_db"), std::string::npos) << out;
  EXPECT_EQ(out.find("Typed-In-URL-99"), std::string::npos) << out;
  EXPECT_EQ(out.find("Ops-Secret-77"), std::string::npos) << out;
}

}  // namespace
}  // namespace scadas
