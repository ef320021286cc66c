// PostgresServer: a real, throwaway PostgreSQL 15 for the fleet tests.
//
// Create() runs initdb in a fresh temporary directory and starts the server
// on a free 127.0.0.1 port, its unix socket in that directory. The superuser
// (`postgres`) logs in without a password on the socket only; every TCP
// login needs a password (scram-sha-256). The destructor stops the server
// (pg_ctl stop -m fast) and removes the directory.
//
// initdb refuses to run as root (CI does): then the server binaries run as
// the `postgres` system user (installed with postgresql-15) through runuser,
// and the directory is handed to that user.
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "scadas/core/status.hpp"

namespace scadas::testing {

class PostgresServer {
 public:
  // Where Debian's postgresql-15 puts the server binaries.
  static constexpr const char* kBinDir = "/usr/lib/postgresql/15/bin";
  // False when postgresql-15 is not installed (the tests then skip).
  static bool Installed();

  static Result<std::unique_ptr<PostgresServer>> Create();

  PostgresServer(const PostgresServer&) = delete;
  PostgresServer& operator=(const PostgresServer&) = delete;
  ~PostgresServer();

  // Starts the stopped server again, on the same port and data directory.
  Status Start();
  // Stops it as a crash would (pg_ctl stop -m immediate): the next Start()
  // runs crash recovery.
  Status Kill();

  int port() const { return port_; }
  const std::string& socket_dir() const { return dir_; }
  // The superuser's conninfo over the unix socket (trust, no password).
  std::string SuperuserConninfo(const std::string& dbname = "postgres") const;
  // A postgresql:// URL over TCP to `port` (default: the server's own).
  std::string TcpUrl(const std::string& user, const std::string& password,
                     const std::string& dbname = "postgres", int port = 0) const;
  // The server's log (startup errors, crash recovery), for failure messages.
  std::string Log() const;

 private:
  PostgresServer() = default;
  Status InitDb();
  Status RunAsServerUser(const std::vector<std::string>& argv) const;

  std::string dir_;  // temp dir: data/, the socket, logs
  int port_ = 0;
  bool running_ = false;
};

// A TCP port on 127.0.0.1 nobody listens on right now.
int FreeTcpPort();

}  // namespace scadas::testing
