// The test PostgreSQL itself: it starts, answers on its port, survives a
// crash (Kill + Start), and leaves nothing behind.
#include <gtest/gtest.h>
#include <sys/wait.h>

#include <cstdlib>
#include <filesystem>
#include <string>

#include "postgres_server.hpp"

namespace scadas::testing {
namespace {

bool Ready(const PostgresServer& pg) {
  std::string cmd = std::string(PostgresServer::kBinDir) + "/pg_isready -q -h 127.0.0.1 -p " +
                    std::to_string(pg.port());
  return std::system(cmd.c_str()) == 0;
}

TEST(PostgresServerTest, StartsKillsRestartsAndCleansUp) {
  if (!PostgresServer::Installed()) GTEST_SKIP() << "postgresql-15 is not installed";
  std::string dir;
  {
    auto pg = PostgresServer::Create();
    ASSERT_TRUE(pg.ok()) << pg.status().ToString();
    dir = (*pg)->socket_dir();
    EXPECT_TRUE(Ready(**pg));
    ASSERT_TRUE((*pg)->Kill().ok());
    EXPECT_FALSE(Ready(**pg));
    ASSERT_TRUE((*pg)->Start().ok()) << (*pg)->Log();
    EXPECT_TRUE(Ready(**pg));
  }
  EXPECT_FALSE(std::filesystem::exists(dir));
}

}  // namespace
}  // namespace scadas::testing
