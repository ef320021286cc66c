// A fleet database on a throwaway PostgreSQL, for the fleet suites: the
// server, a superuser connection over its socket, and login roles.
#pragma once

#include <gtest/gtest.h>

#include <memory>
#include <string>

#include "fleet_schema.hpp"
#include "pg_connection.hpp"
#include "postgres_server.hpp"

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
    Status s = admin_->Exec("CREATE ROLE " + name + " LOGIN PASSWORD '" + password + "' IN ROLE " +
                            group);
    ASSERT_TRUE(s.ok()) << s.ToString();
  }
  std::unique_ptr<PgConnection> Login(const std::string& name, const std::string& password) {
    auto c = PgConnection::Connect(PgOptions(pg_->TcpUrl(name, password)));
    EXPECT_TRUE(c.ok()) << c.status().ToString();
    return c.ok() ? std::move(*c) : nullptr;
  }
  long long Count(const std::string& sql) {
    auto r = admin_->Query(sql);
    EXPECT_TRUE(r.ok()) << r.status().ToString();
    return r.ok() ? r->GetInt(0, 0) : -1;
  }

  std::unique_ptr<testing::PostgresServer> pg_;
  std::unique_ptr<PgConnection> admin_;
};

}  // namespace scadas
