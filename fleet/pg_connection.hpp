// PgConnection: one libpq connection, every call with a deadline.
//
// libpq's blocking calls wait as long as TCP does (minutes on a blackholed
// network). Here the socket is non-blocking and every wait is a poll() on it
// until a deadline; a query that misses it is cancelled (PQcancel, on a
// detached thread since it connects anew and may itself wait) and the
// connection is marked broken, so the caller reconnects. Connecting sets
// connect_timeout and TCP keepalives.
//
// Errors are Status, naming what failed, with the password scrubbed out of
// libpq's text (it can echo parts of the conninfo). Not thread-safe: one
// thread a connection.
#pragma once

#include <chrono>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "scadas/core/status.hpp"

struct pg_conn;    // libpq's PGconn
struct pg_result;  // libpq's PGresult

namespace scadas {

// The rows of one statement (text format). Owns its PGresult.
class PgResult {
 public:
  PgResult() = default;
  explicit PgResult(pg_result* r);
  int rows() const;
  int cols() const;
  bool IsNull(int row, int col) const;
  std::string Get(int row, int col) const;   // "" when null
  long long GetInt(int row, int col) const;  // 0 when null
  double GetDouble(int row, int col) const;  // 0 when null

 private:
  struct Clear {
    void operator()(pg_result* r) const;
  };
  std::shared_ptr<pg_result> r_;
};

using PgParams = std::vector<std::optional<std::string>>;  // nullopt is SQL NULL

struct PgConnectOptions {
  std::string url;                      // URI or conninfo; may carry a password
  std::optional<std::string> password;  // overrides one in the URL (e.g. from a file)
  std::optional<std::string> dbname;    // overrides the URL's database
  std::chrono::milliseconds connect_timeout{5000};
  std::chrono::milliseconds query_timeout{5000};  // the default for Query()
  std::string application_name = "scadas";
};

class PgConnection {
 public:
  static Result<std::unique_ptr<PgConnection>> Connect(const PgConnectOptions& options);

  PgConnection(const PgConnection&) = delete;
  PgConnection& operator=(const PgConnection&) = delete;
  ~PgConnection();

  // Runs `sql`: with params, one statement ($1, $2, ...); without, any number
  // of statements (the result is the last one's). `timeout` defaults to the
  // options' query_timeout. On a timeout or a broken link: kUnavailable and
  // healthy() turns false; on an SQL error: kInternal with the SQLSTATE.
  Result<PgResult> Query(const std::string& sql, const PgParams& params = {},
                         std::optional<std::chrono::milliseconds> timeout = std::nullopt);
  Status Exec(const std::string& sql, const PgParams& params = {},
              std::optional<std::chrono::milliseconds> timeout = std::nullopt);

  bool healthy() const { return healthy_; }
  // The URL with its password redacted (what messages name).
  const std::string& redacted_url() const { return redacted_url_; }

 private:
  PgConnection() = default;
  Status Fail(const std::string& what, bool connection_lost);
  Status WaitSocket(bool for_write, std::chrono::steady_clock::time_point deadline,
                    const std::string& what);
  void CancelInBackground();

  pg_conn* conn_ = nullptr;
  std::string Scrub(std::string message) const;

  std::vector<std::string> secrets_;  // passwords, only to scrub them from messages
  std::string redacted_url_;
  std::chrono::milliseconds query_timeout_{5000};
  bool healthy_ = true;
};

}  // namespace scadas
