// The fleet connection: credentials from the environment or a private file,
// passwords never in a message, and no call that outlives its deadline.
#include <arpa/inet.h>
#include <gtest/gtest.h>
#include <netinet/in.h>
#include <sys/socket.h>
#include <sys/stat.h>
#include <unistd.h>

#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <fstream>

#include "pg_connection.hpp"
#include "postgres_server.hpp"
#include "scadas/fleet/fleet_url.hpp"

namespace scadas {
namespace {

using std::chrono::milliseconds;
using testing::PostgresServer;

PgConnectOptions Opts(const std::string& url, std::optional<std::string> password = std::nullopt,
                      milliseconds connect_timeout = milliseconds(5000)) {
  PgConnectOptions o;
  o.url = url;
  o.password = std::move(password);
  o.connect_timeout = connect_timeout;
  return o;
}

TEST(FleetUrlTest, RedactsEveryFormOfPassword) {
  EXPECT_EQ(RedactUrl("postgresql://car:s3cr%40t@db.example:5432/fleet"),
            "postgresql://car:***@db.example:5432/fleet");
  EXPECT_EQ(RedactUrl("postgres://db/fleet?user=car&password=hunter2&sslmode=require"),
            "postgres://db/fleet?user=car&password=***&sslmode=require");
  EXPECT_EQ(RedactUrl("host=db user=car password='a b c' dbname=fleet"),
            "host=db user=car password=*** dbname=fleet");
  EXPECT_EQ(RedactUrl("postgresql://car@db/fleet"), "postgresql://car@db/fleet");
}

TEST(FleetUrlTest, TargetHasNoCredentials) {
  EXPECT_EQ(FleetTarget("postgresql://car:pw@db:5432/fleet"), "postgresql://db:5432/fleet");
  EXPECT_EQ(FleetTarget("postgresql://db/fleet?user=car&password=pw&sslmode=require"),
            "postgresql://db/fleet?sslmode=require");
  EXPECT_EQ(FleetTarget("host=db user=car password=pw dbname=fleet"), "host=db dbname=fleet");
}

TEST(FleetUrlTest, PasswordInUrlIsDecoded) {
  EXPECT_EQ(PasswordInUrl("postgresql://car:s3cr%40t@db/fleet"), "s3cr@t");
  EXPECT_EQ(PasswordInUrl("host=db password='x y'"), "x y");
  EXPECT_EQ(PasswordInUrl("postgresql://car@db/fleet"), "");
}

TEST(FleetUrlTest, PasswordFileMustBePrivate) {
  std::string path = (std::filesystem::temp_directory_path() / "scadas_fleet_pw_test").string();
  { std::ofstream(path) << "topsecret\n"; }
  setenv(kFleetPasswordFileEnv, path.c_str(), 1);
  chmod(path.c_str(), 0644);
  auto shared = PasswordFromFile();
  EXPECT_EQ(shared.status().code(), Status::Code::kFailedPrecondition);
  EXPECT_EQ(shared.status().message().find("topsecret"), std::string::npos);
  chmod(path.c_str(), 0600);
  auto own = PasswordFromFile();
  ASSERT_TRUE(own.ok()) << own.status().ToString();
  EXPECT_EQ(own->value_or(""), "topsecret");
  unsetenv(kFleetPasswordFileEnv);
  std::filesystem::remove(path);
  EXPECT_FALSE(PasswordFromFile()->has_value());
}

TEST(FleetUrlTest, FlagWinsOverEnvironment) {
  setenv(kFleetUrlEnv, "postgresql://env/fleet", 1);
  EXPECT_EQ(FleetUrlFrom("postgresql://flag/fleet").value_or(""), "postgresql://flag/fleet");
  EXPECT_EQ(FleetUrlFrom("").value_or(""), "postgresql://env/fleet");
  unsetenv(kFleetUrlEnv);
  EXPECT_FALSE(FleetUrlFrom("").has_value());
}

class PgConnectionTest : public ::testing::Test {
 protected:
  void SetUp() override {
    if (!PostgresServer::Installed()) GTEST_SKIP() << "postgresql-15 is not installed";
    auto pg = PostgresServer::Create();
    ASSERT_TRUE(pg.ok()) << pg.status().ToString();
    pg_ = std::move(*pg);
    auto admin = PgConnection::Connect(Opts(pg_->SuperuserConninfo()));
    ASSERT_TRUE(admin.ok()) << admin.status().ToString();
    ASSERT_TRUE((*admin)->Exec("CREATE ROLE car LOGIN PASSWORD 'Pa55-word!'").ok());
  }
  std::unique_ptr<PostgresServer> pg_;
};

TEST_F(PgConnectionTest, TcpLoginWithThePasswordFromTheOptions) {
  auto c = PgConnection::Connect(Opts(pg_->TcpUrl("car", ""), "Pa55-word!"));
  ASSERT_TRUE(c.ok()) << c.status().ToString();
  auto r = (*c)->Query("SELECT current_user, $1::int + 1", {std::string("41")});
  ASSERT_TRUE(r.ok()) << r.status().ToString();
  EXPECT_EQ(r->Get(0, 0), "car");
  EXPECT_EQ(r->GetInt(0, 1), 42);
}

TEST_F(PgConnectionTest, WrongPasswordErrorNeverCarriesIt) {
  auto c = PgConnection::Connect(Opts(pg_->TcpUrl("car", "Wr0ng-Secret")));
  ASSERT_FALSE(c.ok());
  EXPECT_EQ(c.status().code(), Status::Code::kUnavailable);
  EXPECT_NE(c.status().message().find("password authentication failed"), std::string::npos)
      << c.status().message();
  EXPECT_EQ(c.status().message().find("Wr0ng-Secret"), std::string::npos) << c.status().message();
  EXPECT_NE(c.status().message().find("car:***@127.0.0.1"), std::string::npos);
}

TEST_F(PgConnectionTest, SqlErrorNamesTheStatementAndState) {
  auto c = PgConnection::Connect(Opts(pg_->SuperuserConninfo()));
  ASSERT_TRUE(c.ok());
  auto r = (*c)->Query("SELECT * FROM no_such_table");
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.status().code(), Status::Code::kInternal);
  EXPECT_NE(r.status().message().find("42P01"), std::string::npos) << r.status().message();
  EXPECT_TRUE((*c)->healthy());  // an SQL error does not break the link
}

TEST_F(PgConnectionTest, SlowQueryIsCancelledAtItsDeadline) {
  auto c = PgConnection::Connect(Opts(pg_->SuperuserConninfo()));
  ASSERT_TRUE(c.ok());
  auto t0 = std::chrono::steady_clock::now();
  auto r = (*c)->Query("SELECT pg_sleep(30)", {}, milliseconds(300));
  auto took = std::chrono::steady_clock::now() - t0;
  EXPECT_EQ(r.status().code(), Status::Code::kUnavailable);
  EXPECT_LT(took, std::chrono::seconds(3));
  EXPECT_FALSE((*c)->healthy());
}

// A peer that completes the TCP handshake and then says nothing (a
// blackholed network, a hung server): the connect gives up at its deadline.
TEST(PgConnectDeadlineTest, SilentPeerTimesOut) {
  int fd = socket(AF_INET, SOCK_STREAM, 0);
  sockaddr_in addr{};
  addr.sin_family = AF_INET;
  addr.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  socklen_t len = sizeof addr;
  ASSERT_EQ(bind(fd, reinterpret_cast<sockaddr*>(&addr), sizeof addr), 0);
  ASSERT_EQ(listen(fd, 4), 0);
  getsockname(fd, reinterpret_cast<sockaddr*>(&addr), &len);
  std::string url = "postgresql://car:pw@127.0.0.1:" + std::to_string(ntohs(addr.sin_port)) + "/x";
  auto t0 = std::chrono::steady_clock::now();
  auto c = PgConnection::Connect(Opts(url, std::nullopt, milliseconds(500)));
  auto took = std::chrono::steady_clock::now() - t0;
  close(fd);
  EXPECT_EQ(c.status().code(), Status::Code::kUnavailable);
  EXPECT_LT(took, std::chrono::seconds(3));
  EXPECT_EQ(c.status().message().find(":pw@"), std::string::npos) << c.status().message();
}

}  // namespace
}  // namespace scadas
