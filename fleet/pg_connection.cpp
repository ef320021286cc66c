#include "pg_connection.hpp"

#include <libpq-fe.h>
#include <poll.h>

#include <cerrno>
#include <cstdlib>
#include <thread>

#include "scadas/fleet/fleet_url.hpp"

namespace scadas {
namespace {

using Clock = std::chrono::steady_clock;

std::string Trimmed(std::string s) {
  while (!s.empty() && (s.back() == '\n' || s.back() == ' ')) s.pop_back();
  return s;
}

// The first line of a statement, for messages ("INSERT INTO fleet_scenes ...").
std::string Summary(const std::string& sql) {
  size_t start = sql.find_first_not_of(" \n\t");
  if (start == std::string::npos) return "";
  std::string line = sql.substr(start, sql.find('\n', start) - start);
  return line.size() > 60 ? line.substr(0, 60) + "..." : line;
}

}  // namespace

PgResult::PgResult(pg_result* r) : r_(r, Clear()) {}
void PgResult::Clear::operator()(pg_result* r) const { PQclear(r); }
int PgResult::rows() const { return r_ ? PQntuples(r_.get()) : 0; }
int PgResult::cols() const { return r_ ? PQnfields(r_.get()) : 0; }
bool PgResult::IsNull(int row, int col) const { return PQgetisnull(r_.get(), row, col) != 0; }
std::string PgResult::Get(int row, int col) const {
  return IsNull(row, col) ? "" : std::string(PQgetvalue(r_.get(), row, col));
}
long long PgResult::GetInt(int row, int col) const {
  return IsNull(row, col) ? 0 : std::atoll(PQgetvalue(r_.get(), row, col));
}
double PgResult::GetDouble(int row, int col) const {
  return IsNull(row, col) ? 0 : std::atof(PQgetvalue(r_.get(), row, col));
}

Result<std::unique_ptr<PgConnection>> PgConnection::Connect(const PgConnectOptions& options) {
  std::unique_ptr<PgConnection> c(new PgConnection());
  c->redacted_url_ = RedactUrl(options.url);
  c->secrets_ = {PasswordInUrl(options.url), options.password.value_or("")};
  c->query_timeout_ = options.query_timeout;
  // libpq counts connect_timeout in whole seconds (at least 2 are honoured).
  std::string timeout_s = std::to_string(std::max<long long>(
      2, std::chrono::duration_cast<std::chrono::seconds>(options.connect_timeout +
                                                          std::chrono::milliseconds(999))
             .count()));
  // Keepalives find a peer that vanished while idle; tcp_user_timeout one
  // that vanished with data in flight.
  std::vector<const char*> keys = {"dbname",           "connect_timeout",     "keepalives",
                                   "keepalives_idle",  "keepalives_interval", "keepalives_count",
                                   "tcp_user_timeout", "application_name"};
  std::vector<const char*> values = {options.url.c_str(),
                                     timeout_s.c_str(),
                                     "1",
                                     "10",
                                     "5",
                                     "3",
                                     "10000",
                                     options.application_name.c_str()};
  if (options.password) {
    keys.push_back("password");
    values.push_back(options.password->c_str());
  }
  if (options.dbname) {  // only the first dbname is expanded as a URL
    keys.push_back("dbname");
    values.push_back(options.dbname->c_str());
  }
  keys.push_back(nullptr);
  values.push_back(nullptr);
  c->conn_ = PQconnectStartParams(keys.data(), values.data(), /*expand_dbname=*/1);
  if (c->conn_ == nullptr) return Status::Internal("libpq: out of memory");
  if (PQstatus(c->conn_) == CONNECTION_BAD) return c->Fail("connecting", true);
  const Clock::time_point deadline = Clock::now() + options.connect_timeout;
  for (PostgresPollingStatusType st = PGRES_POLLING_WRITING;;) {
    if (st == PGRES_POLLING_OK) break;
    if (st == PGRES_POLLING_FAILED) return c->Fail("connecting", true);
    if (Status w = c->WaitSocket(st == PGRES_POLLING_WRITING, deadline, "connecting"); !w.ok()) {
      return w;
    }
    st = PQconnectPoll(c->conn_);
  }
  if (PQsetnonblocking(c->conn_, 1) != 0) return c->Fail("setting non-blocking mode", true);
  return c;
}

PgConnection::~PgConnection() {
  if (conn_ != nullptr) PQfinish(conn_);  // non-blocking: never waits on a dead peer
}

std::string PgConnection::Scrub(std::string message) const {
  for (const std::string& secret : secrets_) message = ScrubSecret(std::move(message), secret);
  return message;
}

Status PgConnection::Fail(const std::string& what, bool connection_lost) {
  if (connection_lost) healthy_ = false;
  std::string msg = conn_ != nullptr ? Trimmed(PQerrorMessage(conn_)) : "";
  msg = Scrub(what + " (" + redacted_url_ + "): " + msg);
  return connection_lost ? Status::Unavailable(msg) : Status::Internal(msg);
}

Status PgConnection::WaitSocket(bool for_write, Clock::time_point deadline,
                                const std::string& what) {
  int fd = PQsocket(conn_);
  if (fd < 0) return Fail(what + ": no socket", true);
  pollfd p{fd, static_cast<short>(for_write ? POLLOUT : POLLIN), 0};
  for (;;) {
    auto left = std::chrono::duration_cast<std::chrono::milliseconds>(deadline - Clock::now());
    if (left.count() <= 0) break;
    int n = poll(&p, 1, static_cast<int>(left.count()));
    if (n > 0) return Status::Ok();
    if (n < 0 && errno != EINTR) return Fail(what + ": poll failed", true);
  }
  healthy_ = false;
  return Status::Unavailable(Scrub(what + " (" + redacted_url_ + "): timed out"));
}

void PgConnection::CancelInBackground() {
  PGcancel* cancel = PQgetCancel(conn_);
  if (cancel == nullptr) return;
  std::thread([cancel] {
    char err[256];
    PQcancel(cancel, err, sizeof err);
    PQfreeCancel(cancel);
  }).detach();
}

Result<PgResult> PgConnection::Query(const std::string& sql, const PgParams& params,
                                     std::optional<std::chrono::milliseconds> timeout) {
  const std::string what = "query " + Summary(sql);
  if (!healthy_) return Status::Unavailable(what + ": the connection is broken");
  const Clock::time_point deadline = Clock::now() + timeout.value_or(query_timeout_);
  int sent = 0;
  if (params.empty()) {
    sent = PQsendQuery(conn_, sql.c_str());
  } else {
    std::vector<const char*> values;
    for (const auto& p : params) values.push_back(p ? p->c_str() : nullptr);
    sent = PQsendQueryParams(conn_, sql.c_str(), static_cast<int>(params.size()), nullptr,
                             values.data(), nullptr, nullptr, 0);
  }
  if (sent == 0) return Fail(what, PQstatus(conn_) == CONNECTION_BAD);
  // Flush the request; the server may answer (and block us) before we finish.
  for (int f = PQflush(conn_); f != 0; f = PQflush(conn_)) {
    if (f < 0) return Fail(what, true);
    if (Status w = WaitSocket(true, deadline, what); !w.ok()) {
      CancelInBackground();
      return w;
    }
    if (PQconsumeInput(conn_) == 0) return Fail(what, true);
  }
  PgResult last;
  std::optional<Status> error;
  for (;;) {
    while (PQisBusy(conn_) == 0) {
      pg_result* r = PQgetResult(conn_);
      if (r == nullptr) {
        if (error) return *error;
        return last;
      }
      ExecStatusType st = PQresultStatus(r);
      if (st == PGRES_FATAL_ERROR || st == PGRES_BAD_RESPONSE || st == PGRES_NONFATAL_ERROR) {
        if (!error) {
          const char* state = PQresultErrorField(r, PG_DIAG_SQLSTATE);
          std::string msg = what + " (" + redacted_url_ + "): " + Trimmed(PQresultErrorMessage(r)) +
                            (state ? std::string(" [SQLSTATE ") + state + "]" : "");
          bool lost = PQstatus(conn_) == CONNECTION_BAD;
          if (lost) healthy_ = false;
          msg = Scrub(msg);
          error = lost ? Status::Unavailable(msg) : Status::Internal(msg);
        }
        PQclear(r);
      } else {
        last = PgResult(r);
      }
    }
    if (Status w = WaitSocket(false, deadline, what); !w.ok()) {
      CancelInBackground();
      return w;
    }
    if (PQconsumeInput(conn_) == 0) return Fail(what, true);
  }
}

Status PgConnection::Exec(const std::string& sql, const PgParams& params,
                          std::optional<std::chrono::milliseconds> timeout) {
  Result<PgResult> r = Query(sql, params, timeout);
  return r.ok() ? Status::Ok() : r.status();
}

}  // namespace scadas
