// A car's login writes only its own vehicles (fleet schema version 3): the
// first login to write a vehicle id claims it, another login's rows for it
// are refused (and stay in that car's outbox, unacknowledged), the owner is
// not bound, and a version-2 fleet with rows migrates.
#include <gtest/gtest.h>
#include <spdlog/sinks/ostream_sink.h>
#include <spdlog/spdlog.h>

#include <sstream>
#include <thread>

#include "fleet_fixture.hpp"
#include "scadas/fleet/fleet_url.hpp"
#include "scadas/fleet/in_memory_source.hpp"

namespace scadas {
namespace {

using std::chrono::milliseconds;

class FleetVehiclesTest : public FleetDbTest {
 protected:
  // fleet_append of one scene row of `vehicle` at `seq`, as `conn`.
  static Result<PgResult> AppendScene(PgConnection& conn, const std::string& vehicle, int seq) {
    return conn.Query(
        "SELECT fleet_append('scene', $1::jsonb)",
        {"[{\"vehicle\": \"" + vehicle + "\", \"seq\": " + std::to_string(seq) +
         ", \"local_id\": " + std::to_string(seq) + ", \"driver\": \"alice\", \"edge\": \"e1\"}]"});
  }
  // The rows that append added; -1 when the fleet refused it.
  static long long Added(PgConnection& conn, const std::string& vehicle, int seq) {
    auto r = AppendScene(conn, vehicle, seq);
    return r.ok() ? r->GetInt(0, 0) : -1;
  }
  // car_a's and car_b's connections, both scadas_fleet_writer logins.
  void LogInTwoCars() {
    AddCarLogin("car_a");
    AddCarLogin("car_b");
    a_ = Login("car_a", kCarPassword);
    b_ = Login("car_b", kCarPassword);
    ASSERT_TRUE(a_ && b_);
  }
  std::unique_ptr<PgConnection> a_, b_;
};

TEST_F(FleetVehiclesTest, SecondLoginCannotAppendAVehicleTheFirstClaimed) {
  StartFleet();
  LogInTwoCars();
  EXPECT_EQ(Added(*a_, "va", 1), 1);
  EXPECT_EQ(Count("SELECT count(*) FROM fleet_vehicles WHERE role_name = 'car_a' "
                  "AND vehicle = 'va'"),
            1);
  auto forged = AppendScene(*b_, "va", 2);
  ASSERT_FALSE(forged.ok());
  EXPECT_NE(forged.status().message().find("vehicle va"), std::string::npos)
      << forged.status().message();
  EXPECT_NE(forged.status().message().find("login car_b is not registered"), std::string::npos)
      << forged.status().message();
  EXPECT_EQ(FleetRows("va"), 1);
  // A batch mixing its own vehicle with another's lands nothing.
  EXPECT_EQ(Added(*b_, "vb", 1), 1);
  auto mixed = b_->Query(
      "SELECT fleet_append('scene', '[{\"vehicle\": \"vb\", \"seq\": 2, \"local_id\": 2, "
      "\"driver\": \"bob\"}, {\"vehicle\": \"va\", \"seq\": 3, \"local_id\": 3, "
      "\"driver\": \"bob\"}]')");
  EXPECT_FALSE(mixed.ok());
  EXPECT_EQ(FleetRows("vb"), 1);
  EXPECT_EQ(FleetRows("va"), 1);
  // The owner (operators' tools, bulk loads) is not bound and claims nothing.
  EXPECT_EQ(Added(*admin_, "va", 4), 1);
  EXPECT_EQ(Added(*admin_, "vc", 1), 1);
  EXPECT_EQ(Count("SELECT count(*) FROM fleet_vehicles WHERE vehicle = 'vc'"), 0);
  // An operator's mapping lets a second login write the vehicle.
  ASSERT_TRUE(admin_
                  ->Exec("INSERT INTO fleet_vehicles (role_name, vehicle) "
                         "VALUES ('car_b', 'va')")
                  .ok());
  EXPECT_EQ(Added(*b_, "va", 5), 1);
  EXPECT_EQ(FleetRows("va"), 3);
  // A car reads no one's mapping.
  EXPECT_FALSE(a_->Query("SELECT * FROM fleet_vehicles").ok());
}

TEST_F(FleetVehiclesTest, ReplicatorRefusedAnotherVehicleKeepsItsRowsAndSaysWhy) {
  StartFleet();
  LogInTwoCars();
  // Car B writes its vehicle first.
  auto b_source = std::make_unique<InMemorySource>("vb");
  for (int t = 0; t < 2; ++t) b_source->AppendTurn("bob", "e1", 30);
  const long long b_rows = static_cast<long long>(b_source->Rows().size());
  auto car_b = Replicator(std::move(b_source), CarOptions(0, "car_b"));
  ASSERT_TRUE(car_b);
  car_b->Start();
  ASSERT_TRUE(WaitAcked(*car_b, b_rows)) << car_b->Progress().last_error;
  car_b->Stop();

  std::ostringstream log;
  auto logger = std::make_shared<spdlog::logger>(
      "capture", std::make_shared<spdlog::sinks::ostream_sink_mt>(log));
  auto previous = spdlog::default_logger();
  spdlog::set_default_logger(logger);
  // Car A's login, with an outbox claiming vehicle vb (more rows than B has,
  // so any that got through would show), and with its own.
  auto forged = std::make_unique<InMemorySource>("vb");
  for (int t = 0; t < 10; ++t) forged->AppendTurn("mallory", "e1", 90, 90);
  InMemorySource* forged_rows = forged.get();
  auto forger = Replicator(std::move(forged), CarOptions(0, "car_a"));
  auto own = std::make_unique<InMemorySource>("va");
  for (int t = 0; t < 3; ++t) own->AppendTurn("alice", "e1", 30);
  const long long own_rows = static_cast<long long>(own->Rows().size());
  auto car_a = Replicator(std::move(own), CarOptions(0, "car_a"));
  ASSERT_TRUE(forger && car_a);
  forger->Start();
  car_a->Start();
  ASSERT_TRUE(WaitAcked(*car_a, own_rows)) << car_a->Progress().last_error;
  ExpectExactlyOnce("va", own_rows);
  ReplicationProgress p;
  for (int i = 0; i < 250 && p.last_error.empty(); ++i) {
    std::this_thread::sleep_for(milliseconds(20));
    p = forger->Progress();
  }
  std::this_thread::sleep_for(milliseconds(300));  // a retry or two
  p = forger->Progress();
  forger->Stop();
  car_a->Stop();
  logger->flush();
  spdlog::set_default_logger(previous);

  EXPECT_EQ(p.acked_seq, 0);
  EXPECT_EQ(p.lag_rows, static_cast<long long>(forged_rows->Rows().size()));
  EXPECT_EQ(*forged_rows->ReplicatedThrough(FleetTarget(CarOptions(0, "car_a").url)), 0);
  EXPECT_NE(p.last_error.find("vehicle vb"), std::string::npos) << p.last_error;
  EXPECT_NE(p.last_error.find("not registered"), std::string::npos) << p.last_error;
  EXPECT_EQ(p.last_error.find(kCarPassword), std::string::npos) << p.last_error;
  EXPECT_EQ(FleetRows("vb"), b_rows);
  EXPECT_EQ(Count("SELECT count(*) FROM fleet_decisions WHERE driver = 'mallory'"), 0);
  // Said once, as an error that does not promise to pass.
  const std::string said = log.str();
  EXPECT_NE(said.find("will not pass by itself"), std::string::npos) << said;
  EXPECT_EQ(said.find("will not pass by itself"), said.rfind("will not pass by itself")) << said;
  EXPECT_EQ(said.find(kCarPassword), std::string::npos) << said;
}

TEST_F(FleetVehiclesTest, VersionTwoWithRowsMigratesAndItsVehiclesAreClaimedOnNextWrite) {
  StartFleet(2);
  LogInTwoCars();
  ASSERT_TRUE(admin_
                  ->Exec("INSERT INTO fleet_scenes (vehicle, seq, local_id, driver, edge) "
                         "VALUES ('va', 1, 1, 'alice', 'e1'), ('vb', 1, 1, 'bob', 'e1');"
                         "INSERT INTO fleet_decisions (vehicle, seq, local_id, driver, edge, "
                         "decision, final_mph) VALUES ('va', 2, 1, 'alice', 'e1', 'accepted', 30)")
                  .ok());
  Status s = MigrateFleetSchema(*admin_);
  ASSERT_TRUE(s.ok()) << s.ToString();
  EXPECT_EQ(*FleetSchemaVersion(*admin_), 3);
  EXPECT_EQ(FleetRows("va"), 2);
  EXPECT_EQ(FleetRows("vb"), 1);
  EXPECT_EQ(Count("SELECT count(*) FROM fleet_vehicles"), 0);
  // The idempotent append still ignores a row the fleet has, and claims.
  EXPECT_EQ(Added(*a_, "va", 1), 0);
  EXPECT_EQ(Added(*a_, "va", 3), 1);
  EXPECT_EQ(Added(*b_, "va", 4), -1);
  EXPECT_EQ(Added(*b_, "vb", 2), 1);
  EXPECT_EQ(FleetRows("va"), 3);
  EXPECT_EQ(FleetRows("vb"), 2);
  // Version 2's direct INSERT for cars is gone.
  EXPECT_FALSE(a_->Exec("INSERT INTO fleet_scenes (vehicle, seq, local_id, driver) "
                        "VALUES ('vb', 9, 9, 'x')")
                   .ok());
}

}  // namespace
}  // namespace scadas
