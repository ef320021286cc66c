#include "sqlite_db.hpp"

#include <cstring>
#include <utility>

namespace scadas::memory {

Status SqliteStatus(int rc, sqlite3* db, const std::string& what, const std::string& path) {
  std::string detail = db != nullptr ? sqlite3_errmsg(db) : sqlite3_errstr(rc);
  switch (rc & 0xff) {
    case SQLITE_FULL:
      return Status::IOError(
          "the disk is full while " + what + " (" + path +
          "): nothing was written and everything stored before is intact; free some space");
    case SQLITE_READONLY:
      return Status::FailedPrecondition("the memory database " + path + " is read-only (" + detail +
                                        "); fix its permissions or pass another --memory");
    case SQLITE_NOTADB:
    case SQLITE_CORRUPT:
      return Status::InvalidArgument(
          path + " is not a scadas memory database or is corrupt (" + detail +
          "); it was left untouched: move it away or pass another --memory");
    case SQLITE_BUSY:
    case SQLITE_LOCKED:
      return Status::Unavailable("the memory database " + path +
                                 " is locked by another process while " + what + " (" + detail +
                                 ")");
    case SQLITE_CANTOPEN:
    case SQLITE_PERM:
    case SQLITE_AUTH:
      return Status::IOError("cannot open the memory database " + path + " (" + detail + ")");
    case SQLITE_IOERR:
      return Status::IOError("I/O error while " + what + " (" + path + "): " + detail);
    default:
      return Status::Internal("SQLite error while " + what + " (" + path + "): " + detail);
  }
}

Status Exec(sqlite3* db, const char* sql, const std::string& what, const std::string& path) {
  char* err = nullptr;
  int rc = sqlite3_exec(db, sql, nullptr, nullptr, &err);
  sqlite3_free(err);
  return rc == SQLITE_OK ? Status::Ok() : SqliteStatus(rc, db, what, path);
}

Result<long long> QueryInt(sqlite3* db, const std::string& sql, const std::string& what,
                           const std::string& path) {
  Stmt st(db, sql.c_str());
  if (!st.ok()) return SqliteStatus(st.prepare_rc(), db, what, path);
  int rc = st.Step();
  if (rc != SQLITE_ROW) return SqliteStatus(rc, db, what, path);
  return st.Int(0);
}

Status PrepareOnce(sqlite3* db, std::unique_ptr<Stmt>* slot, const char* sql,
                   const std::string& what, const std::string& path) {
  if (!*slot) *slot = std::make_unique<Stmt>(db, sql);
  return (*slot)->ok() ? Status::Ok() : SqliteStatus((*slot)->prepare_rc(), db, what, path);
}

ReadTransaction::ReadTransaction(sqlite3* db) : db_(db), own_(sqlite3_get_autocommit(db) != 0) {
  if (own_) own_ = sqlite3_exec(db_, "BEGIN", nullptr, nullptr, nullptr) == SQLITE_OK;
}
ReadTransaction::~ReadTransaction() {
  if (own_) sqlite3_exec(db_, "COMMIT", nullptr, nullptr, nullptr);
}

WriteTransaction::WriteTransaction(sqlite3* db, std::string what, std::string path)
    : db_(db),
      what_(std::move(what)),
      path_(std::move(path)),
      nested_(sqlite3_get_autocommit(db) == 0) {
  begun_ = Exec(db_, nested_ ? "SAVEPOINT scadas_write" : "BEGIN IMMEDIATE", what_, path_);
  open_ = begun_.ok();
}

WriteTransaction::~WriteTransaction() {
  if (!open_) return;
  sqlite3_exec(db_, nested_ ? "ROLLBACK TO scadas_write; RELEASE scadas_write" : "ROLLBACK",
               nullptr, nullptr, nullptr);
}

Status WriteTransaction::Commit() {
  if (!begun_.ok()) return begun_;
  Status s = Exec(db_, nested_ ? "RELEASE scadas_write" : "COMMIT", what_, path_);
  if (s.ok()) open_ = false;
  return s;
}

FullSync::FullSync(sqlite3* db) : db_(db) {
  sqlite3_exec(db_, "PRAGMA synchronous=FULL", nullptr, nullptr, nullptr);
}
FullSync::~FullSync() { sqlite3_exec(db_, "PRAGMA synchronous=NORMAL", nullptr, nullptr, nullptr); }

Stmt::Stmt(sqlite3* db, const char* sql) {
  prepare_rc_ = sqlite3_prepare_v2(db, sql, -1, &stmt_, nullptr);
  if (prepare_rc_ != SQLITE_OK) {
    sqlite3_finalize(stmt_);
    stmt_ = nullptr;
  }
}

Stmt::~Stmt() { sqlite3_finalize(stmt_); }

void Stmt::Reset() {
  sqlite3_reset(stmt_);
  sqlite3_clear_bindings(stmt_);
}
void Stmt::Bind(int i, long long v) { sqlite3_bind_int64(stmt_, i, v); }
void Stmt::Bind(int i, double v) { sqlite3_bind_double(stmt_, i, v); }
void Stmt::Bind(int i, const std::string& v) {
  sqlite3_bind_text(stmt_, i, v.data(), static_cast<int>(v.size()), SQLITE_TRANSIENT);
}
void Stmt::Bind(int i, std::optional<double> v) {
  if (v) {
    Bind(i, *v);
  } else {
    BindNull(i);
  }
}
void Stmt::Bind(int i, std::optional<std::string> v) {
  if (v) {
    Bind(i, *v);
  } else {
    BindNull(i);
  }
}
void Stmt::BindBlob(int i, const void* data, int bytes) {
  sqlite3_bind_blob(stmt_, i, data, bytes, SQLITE_TRANSIENT);
}
void Stmt::BindNull(int i) { sqlite3_bind_null(stmt_, i); }

int Stmt::Step() { return sqlite3_step(stmt_); }

bool Stmt::IsNull(int col) const { return sqlite3_column_type(stmt_, col) == SQLITE_NULL; }
long long Stmt::Int(int col) const { return sqlite3_column_int64(stmt_, col); }
double Stmt::Double(int col) const { return sqlite3_column_double(stmt_, col); }
std::optional<double> Stmt::OptDouble(int col) const {
  if (IsNull(col)) return std::nullopt;
  return Double(col);
}
std::string Stmt::Text(int col) const {
  const unsigned char* t = sqlite3_column_text(stmt_, col);
  return t != nullptr ? std::string(reinterpret_cast<const char*>(t)) : std::string();
}
std::vector<float> Stmt::Floats(int col) const {
  const void* p = sqlite3_column_blob(stmt_, col);
  int bytes = sqlite3_column_bytes(stmt_, col);
  std::vector<float> v(static_cast<size_t>(bytes) / sizeof(float));
  if (p != nullptr && !v.empty()) std::memcpy(v.data(), p, v.size() * sizeof(float));
  return v;
}

}  // namespace scadas::memory
