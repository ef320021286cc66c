// A thin RAII layer over the SQLite C API, private to memory/: statements
// that finalise themselves and SQLite result codes turned into Status.
#pragma once

#include <sqlite3.h>

#include <optional>
#include <string>
#include <vector>

#include "scadas/core/status.hpp"

namespace scadas::memory {

// A Status for SQLite result `rc` while doing `what` on the file at `path`,
// worded for the person who has to act on it (disk full, read-only, corrupt,
// locked).
Status SqliteStatus(int rc, sqlite3* db, const std::string& what, const std::string& path);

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

}  // namespace scadas::memory
