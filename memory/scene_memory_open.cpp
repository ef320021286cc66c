// Opening a scene memory: the path, the SQLite file, the schema, the index.
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <system_error>

#include "scadas/core/process_tuning.hpp"
#include "schema.hpp"
#include "sqlite_scene_memory.hpp"

namespace scadas {

std::string_view ToString(DriverDecision d) {
  switch (d) {
    case DriverDecision::kAccepted:
      return "accepted";
    case DriverDecision::kRejected:
      return "rejected";
    case DriverDecision::kModified:
      return "modified";
  }
  return "accepted";
}

std::string IndexPathFor(const std::string& db_path) { return db_path + ".faiss"; }

std::string DefaultMemoryPath() {
  const char* xdg = std::getenv("XDG_DATA_HOME");
  if (xdg != nullptr && *xdg != '\0') return std::string(xdg) + "/scadas/memory.db";
  const char* home = std::getenv("HOME");
  std::string base = home != nullptr && *home != '\0' ? home : ".";
  return base + "/.local/share/scadas/memory.db";
}

Result<std::unique_ptr<SceneMemory>> SceneMemory::Open(const SceneMemoryOptions& options,
                                                       const std::string& path) {
  Result<std::unique_ptr<memory::SqliteSceneMemory>> m =
      memory::OpenSqliteSceneMemory(options, path);
  if (!m.ok()) return m.status();
  return std::unique_ptr<SceneMemory>(std::move(*m));
}

namespace memory {
namespace {

// Refuses a path that cannot be a writable (or, read-only, an existing)
// database file before SQLite is asked, so the message names the cause;
// creates the missing folder of a new one.
Status CheckPath(const SceneMemoryOptions& options, const std::string& path) {
  namespace fs = std::filesystem;
  std::error_code ec;
  bool exists = fs::exists(path, ec);
  if (!exists) {
    if (options.read_only || !options.create_if_missing) {
      return Status::NotFound("no memory database at " + path);
    }
    fs::path parent = fs::path(path).parent_path();
    if (!parent.empty() && !fs::exists(parent, ec)) {
      fs::create_directories(parent, ec);
      if (ec) return Status::IOError("cannot create " + parent.string() + ": " + ec.message());
    }
  } else if (fs::is_directory(path, ec)) {
    return Status::InvalidArgument(path + " is a directory, not a memory database file");
  }
  if (!options.read_only) {
    fs::path parent = fs::path(path).parent_path();
    std::string dir = parent.empty() ? "." : parent.string();
    if ((exists && access(path.c_str(), W_OK) != 0) || access(dir.c_str(), W_OK) != 0) {
      return Status::FailedPrecondition(
          "the memory database " + path +
          " is read-only (no write permission on the file or its folder); "
          "fix the permissions or pass another --memory");
    }
  }
  return Status::Ok();
}

}  // namespace

Result<std::unique_ptr<SqliteSceneMemory>> OpenSqliteSceneMemory(const SceneMemoryOptions& options,
                                                                 const std::string& path) {
  if (path.empty()) return Status::InvalidArgument("no memory database path given");
  scadas::KeepFrameBuffersInTheHeap();
  if (Status s = CheckPath(options, path); !s.ok()) return s;
  int flags =
      options.read_only ? SQLITE_OPEN_READONLY : (SQLITE_OPEN_READWRITE | SQLITE_OPEN_CREATE);
  sqlite3* db = nullptr;
  int rc = sqlite3_open_v2(path.c_str(), &db, flags | SQLITE_OPEN_NOMUTEX, nullptr);
  if (rc != SQLITE_OK) {
    Status s = SqliteStatus(rc, db, "opening", path);
    sqlite3_close(db);
    return s;
  }
  sqlite3_busy_timeout(db, 5000);
  auto memory = std::make_unique<SqliteSceneMemory>(options, path, db);
  if (Status s = memory->Init(); !s.ok()) return s;
  return memory;
}

SqliteSceneMemory::SqliteSceneMemory(SceneMemoryOptions options, std::string path, sqlite3* db)
    : options_(std::move(options)),
      path_(std::move(path)),
      index_path_(IndexPathFor(path_)),
      db_(db),
      index_(db_, path_, index_path_, options_.read_only, options_.hnsw_threshold) {}

SqliteSceneMemory::~SqliteSceneMemory() {
  index_.SaveOnClose();
  // Statements first: SQLite closes no connection with statements left.
  anchor_.reset();
  same_view_.reset();
  recall_row_.reset();
  decision_row_.reset();
  for (std::unique_ptr<Stmt>& st : outbox_) st.reset();
  sqlite3_close(db_);
}

Status SqliteSceneMemory::Init() {
  if (Status s = CheckAndMigrate(db_, options_, path_); !s.ok()) return s;
  vehicle_ = !options_.vehicle.empty() ? options_.vehicle : GetMeta(db_, "vehicle_id").value_or("");
  return index_.LoadOrRebuild();
}

}  // namespace memory
}  // namespace scadas
