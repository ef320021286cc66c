// `scadas fleet init` and the recipe at the top of docs/fleet.md, run on a
// fresh PostgreSQL as an operator would: the binary, psql and a car.
#include <gtest/gtest.h>
#include <sys/wait.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <sstream>
#include <thread>

#include "fleet_fixture.hpp"

namespace scadas {
namespace {

namespace fs = std::filesystem;

// The ```sh block after the recipe's marker in docs/fleet.md.
std::string RecipeFromDocs() {
  std::ifstream in(std::string(SCADAS_SOURCE_DIR) + "/docs/fleet.md");
  std::string line, block;
  bool marked = false, inside = false;
  while (std::getline(in, line)) {
    if (inside) {
      if (line == "```") return block;
      block += line + "\n";
    } else if (line.rfind("<!-- the recipe:", 0) == 0) {
      marked = true;
    } else if (marked && line == "```sh") {
      inside = true;
    }
  }
  return "";
}

class FleetInitTest : public FleetDbTest {
 protected:
  void SetUp() override {
    StartFleet(SchemaAtStart());
    if (IsSkipped() || HasFatalFailure()) return;
    dir_ = pg_->socket_dir() + "/work";
    fs::create_directories(dir_);
    // The recipe says build/scadas, from the checkout: the same path here.
    fs::create_directory_symlink(fs::path(SCADAS_BINARY).parent_path(), dir_ + "/build");
  }
  virtual int SchemaAtStart() const { return 0; }  // a fresh database

  // Runs `script` with bash in dir_ as the recipe's reader would, where
  // PGHOST and PGPORT name the test's server (the URLs in the recipe name
  // neither, so libpq takes them from there); stdout and stderr, exit code.
  std::string Bash(const std::string& script, int* code) {
    const std::string path = dir_ + "/script.sh";
    std::ofstream(path) << script;
    std::string cmd = "cd '" + dir_ + "' && PGHOST='" + pg_->socket_dir() +
                      "' PGPORT=" + std::to_string(pg_->port()) + " bash " + path + " 2>&1";
    FILE* p = popen(cmd.c_str(), "r");
    std::string out;
    char buf[4096];
    for (size_t n; (n = fread(buf, 1, sizeof buf, p)) > 0;) out.append(buf, n);
    int status = pclose(p);
    *code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
    return out;
  }
  // scadas as the owner, over the socket (what `sudo -u postgres` gives on Debian).
  std::string Owner(const std::string& args, int* code) {
    return Bash("PGUSER=postgres build/scadas --fleet postgresql:///postgres " + args + "\n", code);
  }

  std::string dir_;
};

// Step 1 of the recipe, starting PostgreSQL, is the fixture's (a throwaway
// server, not Debian's cluster); `sudo -u postgres` is a login as postgres.
// Everything else runs as written.
constexpr const char* kRecipePrelude = R"SH(set -euo pipefail
pg_ctlcluster() { echo "(PostgreSQL 15 runs already: the test's, on port $PGPORT)"; }
sudo() {
  if [ "$1" = -u ]; then local user=$2; shift 2; PGUSER=$user "$@"; else "$@"; fi
}
set -x
)SH";

TEST_F(FleetInitTest, TheRecipeInTheDocsRunsOnAFreshDatabase) {
  const std::string recipe = RecipeFromDocs();
  ASSERT_NE(recipe.find("fleet init"), std::string::npos) << "no recipe block in docs/fleet.md";
  ASSERT_NE(recipe.find("--fleet"), std::string::npos) << recipe;
  int code = -1;
  std::string out = Bash(kRecipePrelude + recipe, &code);
  ASSERT_EQ(code, 0) << out;
  EXPECT_NE(out.find("fleet schema created at version " + std::to_string(kFleetSchemaVersion)),
            std::string::npos)
      << out;
  EXPECT_NE(out.find("IN ROLE scadas_fleet_writer;"), std::string::npos) << out;
  EXPECT_EQ(out.find("rows wait in this car's outbox"), std::string::npos) << out;
  // The car's rows are in the fleet, under the car's login.
  EXPECT_GT(Count("SELECT count(*) FROM fleet_scenes"), 0);
  EXPECT_GT(Count("SELECT count(*) FROM fleet_commands"), 0);
  EXPECT_EQ(Count("SELECT count(*) FROM fleet_vehicles WHERE role_name = 'car1'"), 1);
  EXPECT_NE(out.find("1 vehicles"), std::string::npos) << out;  // the last step, fleet stats
  // A second init changes nothing and says so.
  std::string again = Owner("fleet init", &code);
  ASSERT_EQ(code, 0) << again;
  EXPECT_NE(again.find("up to date"), std::string::npos) << again;
  EXPECT_NE(again.find("car1 is there already"), std::string::npos) << again;
}

TEST_F(FleetInitTest, StatsAndAuditBeforeInitSayToRunIt) {
  int code = -1;
  for (const char* cmd : {"fleet stats", "fleet audit --place e1@10", "fleet stats --json"}) {
    std::string out = Owner(cmd, &code);
    EXPECT_EQ(code, 2) << cmd << ": " << out;
    EXPECT_NE(out.find("no fleet schema yet: run `scadas --fleet URL fleet init`"),
              std::string::npos)
        << cmd << ": " << out;
  }
}

TEST_F(FleetInitTest, ThePrintedLoginsWorkAndASecondRunIsUpToDate) {
  int code = -1;
  std::string out = Owner("fleet init --json --driver bob", &code);
  ASSERT_EQ(code, 0) << out;
  auto j = nlohmann::json::parse(out);
  EXPECT_EQ(j["version_before"], 0);
  EXPECT_EQ(j["schema_version"], kFleetSchemaVersion);
  EXPECT_FALSE(j["up_to_date"].get<bool>());
  ASSERT_EQ(j["logins"].size(), 3u);
  std::map<std::string, std::string> password;  // login -> the one its CREATE ROLE set
  for (const auto& l : j["logins"]) {
    ASSERT_FALSE(l["exists"].get<bool>());
    for (const auto& sql : l["sql"]) {
      const std::string line = sql.get<std::string>();
      ASSERT_TRUE(admin_->Exec(line).ok()) << line;
      if (size_t at = line.find("PASSWORD '"); at != std::string::npos) {
        password[l["login"].get<std::string>()] =
            line.substr(at + 10, line.find('\'', at + 10) - at - 10);
      }
    }
  }
  ASSERT_EQ(password.size(), 3u);
  EXPECT_NE(password["car1"], password["ops"]);
  // Each login has its kind's rights: the operator and the driver read, the car does not.
  admin_->Exec(
      "INSERT INTO fleet_scenes (vehicle, seq, local_id, driver) VALUES ('v', 1, 1, 'bob'), "
      "('v', 2, 2, 'carol')");
  auto ops = Login("ops", password["ops"]);
  auto bob = Login("bob", password["bob"]);
  auto car = Login("car1", password["car1"]);
  ASSERT_TRUE(ops && bob && car);
  EXPECT_EQ(ops->Query("SELECT count(*) FROM fleet_scenes")->GetInt(0, 0), 2);
  EXPECT_EQ(bob->Query("SELECT count(*) FROM fleet_scenes")->GetInt(0, 0), 1);  // his own
  EXPECT_FALSE(car->Query("SELECT count(*) FROM fleet_scenes").ok());
  // Again: nothing to migrate, nothing to create.
  out = Owner("fleet init --json --driver bob", &code);
  ASSERT_EQ(code, 0) << out;
  j = nlohmann::json::parse(out);
  EXPECT_TRUE(j["up_to_date"].get<bool>());
  for (const auto& l : j["logins"]) {
    EXPECT_TRUE(l["exists"].get<bool>()) << l.dump();
    EXPECT_TRUE(l["sql"].empty()) << l.dump();
  }
  // A car's login may not run it.
  std::string refused =
      Bash("PGPASSWORD=" + password["car1"] +
               " build/scadas --fleet postgresql://car1@localhost/postgres fleet init\n",
           &code);
  EXPECT_EQ(code, 2) << refused;
  EXPECT_NE(refused.find("runs as the fleet database's owner"), std::string::npos) << refused;
  std::string bad = Owner("fleet init --car 'Car-1'", &code);
  EXPECT_EQ(code, 2) << bad;
  EXPECT_NE(bad.find("login name 'Car-1'"), std::string::npos) << bad;
}

TEST_F(FleetInitTest, ACarOnAFleetWithoutASchemaIsToldWhoSetsItUp) {
  // A login in no group yet: what an operator has before fleet init.
  ASSERT_TRUE(
      admin_->Exec("CREATE ROLE car LOGIN PASSWORD '" + std::string(kCarPassword) + "'").ok());
  auto source = std::make_unique<InMemorySource>("va");
  source->AppendTurn("d1", "e1", 30);
  FleetReplicatorOptions o = CarOptions();
  o.migrate = true;  // as a car's replicator does
  auto r = Replicator(std::move(source), o);
  ASSERT_TRUE(r);
  r->Start();
  std::string error;
  for (int i = 0; i < 250 && error.empty(); ++i) {
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
    error = r->Progress().last_error;
  }
  EXPECT_NE(error.find("the database's owner runs `scadas fleet init`"), std::string::npos)
      << error;
  EXPECT_GT(r->Progress().lag_rows, 0);  // the rows wait in the outbox
  // The owner sets the fleet up and makes the login a car: the rows go, no restart.
  ASSERT_TRUE(MigrateFleetSchema(*admin_).ok());
  ASSERT_TRUE(admin_->Exec("GRANT scadas_fleet_writer TO car").ok());
  EXPECT_TRUE(WaitAcked(*r, 3)) << r->Progress().last_error;
  r->Stop();
  ExpectExactlyOnce("va", 3);
}

class FleetInitOnVersion2Test : public FleetInitTest {
  int SchemaAtStart() const override { return 2; }
};

TEST_F(FleetInitOnVersion2Test, InitMigratesAnOlderSchema) {
  int code = -1;
  std::string out = Owner("fleet init", &code);
  ASSERT_EQ(code, 0) << out;
  EXPECT_NE(out.find("migrated from version 2 to " + std::to_string(kFleetSchemaVersion)),
            std::string::npos)
      << out;
  EXPECT_EQ(Count("SELECT max(version) FROM fleet_schema_version"), kFleetSchemaVersion);
}

}  // namespace
}  // namespace scadas
