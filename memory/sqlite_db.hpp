// A thin RAII layer over the SQLite C API, private to memory/: statements
// that finalise themselves and SQLite result codes turned into Status.
#pragma once

#include <sqlite3.h>

#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "scadas/core/status.hpp"

namespace scadas::memory {

// A Status for SQLite result `rc` while doing `what` on the file at `path`,
// worded for the person who has to act on it (disk full, read-only, corrupt,
// locked).
Status SqliteStatus(int rc, sqlite3* db, const std::string& what, const std::string& path);

// Runs `sql` (one or more statements, no rows wanted); errors as SqliteStatus.
Status Exec(sqlite3* db, const char* sql, const std::string& what, const std::string& path);

// The first column of the first row of `sql` (a count, a version, an id).
Result<long long> QueryInt(sqlite3* db, const std::string& sql, const std::string& what,
                           const std::string& path);

// A read transaction for the length of a scope (none when one is open), so
// several reads see one snapshot and take the lock once.
class ReadTransaction {
 public:
  explicit ReadTransaction(sqlite3* db);
  ~ReadTransaction();
  ReadTransaction(const ReadTransaction&) = delete;
  ReadTransaction& operator=(const ReadTransaction&) = delete;

 private:
  sqlite3* db_;
  bool own_;
};

// A write transaction for the length of a scope: BEGIN IMMEDIATE, or a
// savepoint inside the caller's transaction (the bench batches its inserts).
// Rolled back unless Commit() succeeds, so a failed write leaves nothing.
class WriteTransaction {
 public:
  WriteTransaction(sqlite3* db, std::string what, std::string path);
  ~WriteTransaction();
  WriteTransaction(const WriteTransaction&) = delete;
  WriteTransaction& operator=(const WriteTransaction&) = delete;

  // How beginning went (check it before writing).
  const Status& begun() const { return begun_; }
  Status Commit();

 private:
  sqlite3* db_;
  std::string what_;
  std::string path_;
  bool nested_;
  bool open_ = false;
  Status begun_;
};

// synchronous=FULL for the length of a scope: confirmations and commands are
// the driver's word, synced to disk before the call returns, whatever the
// default (NORMAL) for the cheaper rows.
class FullSync {
 public:
  explicit FullSync(sqlite3* db);
  ~FullSync();
  FullSync(const FullSync&) = delete;
  FullSync& operator=(const FullSync&) = delete;

 private:
  sqlite3* db_;
};

class Stmt {
 public:
  Stmt(sqlite3* db, const char* sql);
  ~Stmt();
  Stmt(const Stmt&) = delete;
  Stmt& operator=(const Stmt&) = delete;

  int prepare_rc() const { return prepare_rc_; }
  bool ok() const { return stmt_ != nullptr; }

  void Reset();
  void Bind(int i, long long v);
  void Bind(int i, int v) { Bind(i, static_cast<long long>(v)); }
  void Bind(int i, double v);
  void Bind(int i, const std::string& v);
  void Bind(int i, std::optional<double> v);
  void Bind(int i, std::optional<std::string> v);
  void BindBlob(int i, const void* data, int bytes);
  void BindNull(int i);

  // SQLITE_ROW, SQLITE_DONE or an error code.
  int Step();

  bool IsNull(int col) const;
  long long Int(int col) const;
  double Double(int col) const;
  std::optional<double> OptDouble(int col) const;
  std::string Text(int col) const;
  std::vector<float> Floats(int col) const;

 private:
  sqlite3_stmt* stmt_ = nullptr;
  int prepare_rc_ = SQLITE_OK;
};

// For statements kept between calls (the queries every turn runs): prepares
// `sql` into *slot on the first call; the prepare error then and after.
Status PrepareOnce(sqlite3* db, std::unique_ptr<Stmt>* slot, const char* sql,
                   const std::string& what, const std::string& path);

}  // namespace scadas::memory
