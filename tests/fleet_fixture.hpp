// A fleet database on a throwaway PostgreSQL, for the fleet suites: the
// server, a superuser connection over its socket, and login roles.
#pragma once

#include <gtest/gtest.h>

#include <memory>
#include <string>
#include <thread>

#include "fleet_schema.hpp"
#include "pg_connection.hpp"
#include "postgres_server.hpp"
#include "scadas/fleet/fleet_replicator.hpp"
#include "scadas/fleet/in_memory_source.hpp"

namespace scadas {

inline PgConnectOptions PgOptions(const std::string& url,
                                  std::optional<std::string> password = std::nullopt) {
  PgConnectOptions o;
  o.url = url;
  o.password = std::move(password);
  return o;
}

class FleetDbTest : public ::testing::Test {
 protected:
  // Starts the server; migrates to `version` unless it is 0.
  void StartFleet(int version = kFleetSchemaVersion) {
    if (!testing::PostgresServer::Installed()) GTEST_SKIP() << "postgresql-15 is not installed";
    auto pg = testing::PostgresServer::Create();
    ASSERT_TRUE(pg.ok()) << pg.status().ToString();
    pg_ = std::move(*pg);
    admin_ = Admin();
    ASSERT_TRUE(admin_);
    if (version > 0) {
      Status s = MigrateFleetSchema(*admin_, version);
      ASSERT_TRUE(s.ok()) << s.ToString();
    }
  }
  // A new superuser connection (nullptr, and a test failure, if it fails).
  std::unique_ptr<PgConnection> Admin() {
    auto c = PgConnection::Connect(PgOptions(pg_->SuperuserConninfo()));
    EXPECT_TRUE(c.ok()) << c.status().ToString();
    return c.ok() ? std::move(*c) : nullptr;
  }
  // CREATE ROLE name LOGIN PASSWORD password IN ROLE group.
  void CreateLogin(const std::string& name, const std::string& password, const std::string& group) {
    Status s =
        admin_->Exec("CREATE ROLE " + name + " LOGIN PASSWORD '" + password + "' IN ROLE " + group);
    ASSERT_TRUE(s.ok()) << s.ToString();
  }
  std::unique_ptr<PgConnection> Login(const std::string& name, const std::string& password) {
    auto c = PgConnection::Connect(PgOptions(pg_->TcpUrl(name, password)));
    EXPECT_TRUE(c.ok()) << c.status().ToString();
    return c.ok() ? std::move(*c) : nullptr;
  }
  // Replicates all of `source` as the superuser (over the socket), then
  // stops; a test failure if it does not finish in 10 s.
  void ReplicateAll(std::unique_ptr<InMemorySource> source) {
    long long n = static_cast<long long>(source->Rows().size());
    FleetReplicatorOptions o;
    o.url = pg_->SuperuserConninfo();
    o.idle_poll = std::chrono::milliseconds(20);
    auto r = FleetReplicator::Create(std::move(source), o);
    ASSERT_TRUE(r.ok()) << r.status().ToString();
    (*r)->Start();
    for (int i = 0; i < 500 && (*r)->Progress().acked_seq < n; ++i) {
      std::this_thread::sleep_for(std::chrono::milliseconds(20));
    }
    ASSERT_EQ((*r)->Progress().acked_seq, n) << (*r)->Progress().last_error;
  }
  long long Count(const std::string& sql) {
    auto r = admin_->Query(sql);
    EXPECT_TRUE(r.ok()) << r.status().ToString();
    return r.ok() ? r->GetInt(0, 0) : -1;
  }

  // A cars' login (a scadas_fleet_writer; "car" unless a test needs two) and
  // a car's replicator options through it: quick retries and pulls, since
  // the tests cut links.
  static constexpr const char* kCarPassword = "Car-Pa55word";
  void AddCarLogin(const std::string& login = "car") {
    CreateLogin(login, kCarPassword, "scadas_fleet_writer");
  }
  FleetReplicatorOptions CarOptions(int port = 0, const std::string& login = "car") {
    FleetReplicatorOptions o;
    o.url = pg_->TcpUrl(login, kCarPassword, "postgres", port);
    o.batch_rows = 50;
    o.min_backoff = std::chrono::milliseconds(50);
    o.max_backoff = std::chrono::milliseconds(400);
    o.idle_poll = std::chrono::milliseconds(20);
    o.connect_timeout = std::chrono::milliseconds(1000);
    o.query_timeout = std::chrono::milliseconds(1000);
    o.summary_interval = std::chrono::milliseconds(100);
    o.migrate = false;  // the car's role may not; the fixture migrated
    return o;
  }
  // A replicator draining `source` (nullptr, and a test failure, if Create fails).
  std::unique_ptr<FleetReplicator> Replicator(std::unique_ptr<MemoryOutbox> source,
                                              FleetReplicatorOptions o) {
    auto r = FleetReplicator::Create(std::move(source), std::move(o));
    EXPECT_TRUE(r.ok()) << r.status().ToString();
    return r.ok() ? std::move(*r) : nullptr;
  }
  // Waits until the replicator has acknowledged everything up to `seq`.
  bool WaitAcked(const FleetReplicator& r, long long seq,
                 std::chrono::milliseconds limit = std::chrono::milliseconds(20000)) {
    auto end = std::chrono::steady_clock::now() + limit;
    while (std::chrono::steady_clock::now() < end) {
      ReplicationProgress p = r.Progress();
      if (p.acked_seq >= seq && p.lag_rows == 0) return true;
      std::this_thread::sleep_for(std::chrono::milliseconds(20));
    }
    return false;
  }
  long long FleetRows(const std::string& vehicle) {
    return Count("SELECT (SELECT count(*) FROM fleet_scenes WHERE vehicle = '" + vehicle +
                 "') + (SELECT count(*) FROM fleet_recommendations WHERE vehicle = '" + vehicle +
                 "') + (SELECT count(*) FROM fleet_decisions WHERE vehicle = '" + vehicle +
                 "') + (SELECT count(*) FROM fleet_commands WHERE vehicle = '" + vehicle + "')");
  }
  // Every seq 1..n of `vehicle` is in the fleet exactly once, across the tables.
  void ExpectExactlyOnce(const std::string& vehicle, long long n) {
    EXPECT_EQ(FleetRows(vehicle), n);
    EXPECT_EQ(
        Count("SELECT count(DISTINCT seq) FROM (SELECT seq FROM fleet_scenes WHERE vehicle='" +
              vehicle + "' UNION ALL SELECT seq FROM fleet_recommendations WHERE vehicle='" +
              vehicle + "' UNION ALL SELECT seq FROM fleet_decisions WHERE vehicle='" + vehicle +
              "' UNION ALL SELECT seq FROM fleet_commands WHERE vehicle='" + vehicle +
              "') s WHERE seq BETWEEN 1 AND " + std::to_string(n)),
        n);
  }

  std::unique_ptr<testing::PostgresServer> pg_;
  std::unique_ptr<PgConnection> admin_;
};

}  // namespace scadas
