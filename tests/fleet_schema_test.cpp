// The fleet schema: migrations (from nothing, from version 1 with rows, two
// cars at once), drivers' privacy (row-level security) and the k-anonymous
// place aggregate.
#include <gtest/gtest.h>

#include <thread>
#include <vector>

#include "fleet_fixture.hpp"

namespace scadas {
namespace {

class FleetSchemaTest : public FleetDbTest {};

// One accepted decision at e1, bucket 2, fog, day.
std::string Decision(const std::string& vehicle, int seq, const std::string& driver, double mph,
                     const std::string& time = "2026-12-01T10:00:00Z",
                     const std::string& decision = "accepted") {
  return "INSERT INTO fleet_decisions (vehicle, seq, local_id, driver, time, edge, pos_bucket, "
         "weather, light, decision, final_mph) VALUES ('" +
         vehicle + "', " + std::to_string(seq) + ", " + std::to_string(seq) + ", '" + driver +
         "', '" + time + "', 'e1', 2, 'fog', 'day', '" + decision + "', " + std::to_string(mph) +
         ")";
}

TEST_F(FleetSchemaTest, FreshDatabaseMigratesToCurrentOnce) {
  StartFleet(0);
  ASSERT_TRUE(MigrateFleetSchema(*admin_).ok());
  ASSERT_TRUE(MigrateFleetSchema(*admin_).ok());  // a second start: nothing to do
  EXPECT_EQ(*FleetSchemaVersion(*admin_), kFleetSchemaVersion);
  EXPECT_EQ(Count("SELECT count(*) FROM fleet_schema_version"), 1);
}

TEST_F(FleetSchemaTest, CarsStartingAtOnceMigrateOnce) {
  StartFleet(0);
  std::vector<std::unique_ptr<PgConnection>> cars;
  for (int i = 0; i < 4; ++i) cars.push_back(Admin());
  std::vector<Status> results(cars.size());
  std::vector<std::thread> threads;
  for (size_t i = 0; i < cars.size(); ++i) {
    threads.emplace_back([&, i] { results[i] = MigrateFleetSchema(*cars[i]); });
  }
  for (auto& t : threads) t.join();
  for (const Status& s : results) EXPECT_TRUE(s.ok()) << s.ToString();
  EXPECT_EQ(*FleetSchemaVersion(*admin_), kFleetSchemaVersion);
  EXPECT_EQ(Count("SELECT count(*) FROM fleet_schema_version"), 1);
}

TEST_F(FleetSchemaTest, VersionOneWithRowsMigratesKeepingThem) {
  StartFleet(1);
  ASSERT_EQ(*FleetSchemaVersion(*admin_), 1);
  ASSERT_TRUE(
      admin_
          ->Exec(
              "INSERT INTO fleet_scenes (vehicle, seq, local_id, driver, edge) VALUES ('v1', 1, 1, "
              "'alice', 'e1');"
              "INSERT INTO fleet_recommendations (vehicle, seq, local_id, driver, edge, speed_mph) "
              "  VALUES ('v1', 2, 7, 'alice', 'e1', 30);"
              "INSERT INTO fleet_decisions (vehicle, seq, local_id, recommendation_id, edge, "
              "decision, final_mph) "
              "  VALUES ('v1', 3, 1, 7, 'e1', 'accepted', 30), ('v1', 4, 2, NULL, 'e1', "
              "'rejected', NULL);"
              "INSERT INTO fleet_commands (vehicle, seq, local_id, driver, function, ok) "
              "  VALUES ('v1', 5, 1, 'alice', 'set_speed', true)")
          .ok());
  Status s = MigrateFleetSchema(*admin_);
  ASSERT_TRUE(s.ok()) << s.ToString();
  EXPECT_EQ(*FleetSchemaVersion(*admin_), kFleetSchemaVersion);
  EXPECT_EQ(Count("SELECT count(*) FROM fleet_scenes"), 1);
  EXPECT_EQ(Count("SELECT count(*) FROM fleet_recommendations"), 1);
  EXPECT_EQ(Count("SELECT count(*) FROM fleet_decisions"), 2);
  EXPECT_EQ(Count("SELECT count(*) FROM fleet_commands"), 1);
  // The decision's driver comes from its recommendation, else the default.
  EXPECT_EQ(Count("SELECT count(*) FROM fleet_decisions WHERE seq = 3 AND driver = 'alice'"), 1);
  EXPECT_EQ(Count("SELECT count(*) FROM fleet_decisions WHERE seq = 4 AND driver = 'default'"), 1);
}

TEST_F(FleetSchemaTest, DatabaseNewerThanThisBuildIsRefused) {
  StartFleet();
  ASSERT_TRUE(admin_->Exec("UPDATE fleet_schema_version SET version = 99").ok());
  EXPECT_EQ(MigrateFleetSchema(*admin_).code(), Status::Code::kFailedPrecondition);
}

TEST_F(FleetSchemaTest, DriverSeesOnlyTheirOwnRows) {
  StartFleet();
  CreateLogin("alice", "alice-pw", "scadas_fleet_driver");
  CreateLogin("bob", "bob-pw", "scadas_fleet_driver");
  ASSERT_TRUE(
      admin_->Exec("INSERT INTO fleet_drivers VALUES ('alice', 'alice'), ('bob', 'bob')").ok());
  ASSERT_TRUE(admin_
                  ->Exec(Decision("v1", 1, "alice", 30) + ";" + Decision("v1", 2, "bob", 35) + ";" +
                         Decision("v2", 1, "bob", 40))
                  .ok());
  auto alice = Login("alice", "alice-pw");
  ASSERT_TRUE(alice);
  auto rows = alice->Query("SELECT driver, final_mph FROM fleet_decisions");
  ASSERT_TRUE(rows.ok()) << rows.status().ToString();
  ASSERT_EQ(rows->rows(), 1);
  EXPECT_EQ(rows->Get(0, 0), "alice");
  auto bobs = alice->Query("SELECT count(*) FROM fleet_decisions WHERE driver = 'bob'");
  ASSERT_TRUE(bobs.ok());
  EXPECT_EQ(bobs->GetInt(0, 0), 0);
  // Nor can she claim to be bob.
  EXPECT_FALSE(alice->Exec("INSERT INTO fleet_drivers VALUES ('alice', 'bob')").ok());
  EXPECT_FALSE(alice->Exec("UPDATE fleet_drivers SET driver = 'bob'").ok());
}

TEST_F(FleetSchemaTest, CarWritesButCannotReadRows) {
  StartFleet();
  CreateLogin("car1", "car1-pw", "scadas_fleet_writer");
  ASSERT_TRUE(admin_->Exec(Decision("v9", 1, "bob", 35)).ok());
  auto car = Login("car1", "car1-pw");
  ASSERT_TRUE(car);
  // Only through fleet_append (since version 3), which checks the vehicle.
  Status insert = car->Exec(
      "INSERT INTO fleet_decisions (vehicle, seq, local_id, driver, decision) "
      "VALUES ('v1', 1, 1, 'alice', 'accepted')");
  EXPECT_FALSE(insert.ok());
  // The idempotent append: the second time adds nothing.
  const std::string append =
      "SELECT fleet_append('decision', '[{\"vehicle\": \"v1\", \"seq\": 2, \"local_id\": 2, "
      "\"driver\": \"alice\", \"decision\": \"rejected\"}]')";
  auto first = car->Query(append);
  ASSERT_TRUE(first.ok()) << first.status().ToString();
  EXPECT_EQ(first->GetInt(0, 0), 1);
  EXPECT_EQ(car->Query(append)->GetInt(0, 0), 0);
  EXPECT_FALSE(car->Query("SELECT * FROM fleet_decisions").ok());
  EXPECT_FALSE(car->Query("SELECT vehicle, seq FROM fleet_decisions").ok());
  EXPECT_EQ(*FleetSchemaVersion(*car), kFleetSchemaVersion);  // it may check the version
  EXPECT_TRUE(MigrateFleetSchema(*car).ok());                 // and start when it is current
  EXPECT_EQ(Count("SELECT count(*) FROM fleet_decisions"), 2);
}

TEST_F(FleetSchemaTest, AggregateNeedsKDistinctDriversAndNamesNone) {
  StartFleet();
  // Four drivers (bob twice: only his latest choice counts), then a fifth.
  std::string sql = Decision("v1", 1, "alice", 25) + ";" + Decision("v1", 2, "bob", 20) + ";" +
                    Decision("v1", 3, "bob", 30, "2026-12-02T10:00:00Z") + ";" +
                    Decision("v2", 1, "carol", 35) + ";" + Decision("v2", 2, "dave", 40) + ";" +
                    Decision("v2", 3, "erin", 50, "2026-12-01T10:00:00Z", "rejected");
  ASSERT_TRUE(admin_->Exec(sql).ok());
  CreateLogin("car1", "car1-pw", "scadas_fleet_writer");
  auto car = Login("car1", "car1-pw");
  ASSERT_TRUE(car);
  const std::string lookup = "SELECT * FROM fleet_place_summaries(ARRAY['e1'], 5)";
  EXPECT_EQ(car->Query(lookup)->rows(), 0);
  // Asking for k = 1 does not get under the floor.
  EXPECT_EQ(car->Query("SELECT * FROM fleet_place_summaries(ARRAY['e1'], 1)")->rows(), 0);
  // The default driver is one per vehicle: two vehicles' defaults are two drivers.
  ASSERT_TRUE(admin_->Exec(Decision("v3", 1, "default", 30)).ok());
  auto r = car->Query(lookup);
  ASSERT_TRUE(r.ok()) << r.status().ToString();
  ASSERT_EQ(r->rows(), 1);
  EXPECT_EQ(r->cols(), 8);  // edge, bucket, weather, light, drivers, median, p25, p75: no ids
  EXPECT_EQ(r->Get(0, 0), "e1");
  EXPECT_EQ(r->GetInt(0, 1), 2);
  EXPECT_EQ(r->GetInt(0, 4), 5);
  EXPECT_DOUBLE_EQ(r->GetDouble(0, 5), 30);  // {25, 30, 35, 40, 30}
  EXPECT_DOUBLE_EQ(r->GetDouble(0, 6), 30);
  EXPECT_DOUBLE_EQ(r->GetDouble(0, 7), 35);
}

}  // namespace
}  // namespace scadas
