// The scene memory's SQLite schema, private to memory/: the tables, the
// migrations from every older version, and how a row's columns encode a
// scene (facts as names, positions in buckets, times as ISO-8601 UTC).
#pragma once

#include <sqlite3.h>

#include <optional>
#include <string>

#include "scadas/memory/scene_memory.hpp"
#include "sqlite_db.hpp"

namespace scadas::memory {

// Checks that the file at `path` (open as `db`) is a scadas memory database
// this version can read, configures the connection (WAL, sync, cache, memory
// map, the page cap of options.max_page_count) unless read-only, and
// migrates an older schema to kSceneMemorySchemaVersion in one transaction.
// A file that is another SQLite database, or one written by a newer scadas,
// is refused before anything is written to it.
Status CheckAndMigrate(sqlite3* db, const SceneMemoryOptions& options, const std::string& path);

// The anchor bucket of a position along an edge (kPositionBucketM wide).
long long PosBucket(double pos_m);

// The facts stored in columns road, weather, vis, traffic, light of `s`.
SceneFacts FactsFromRow(const Stmt& s, int road, int weather, int vis, int traffic, int light);

// Now as the time columns hold it: ISO-8601 UTC with milliseconds.
std::string IsoNow();

// The meta table: bookkeeping (the last index rebuild) kept with the data.
std::optional<std::string> GetMeta(sqlite3* db, const std::string& key);
// Best effort: a failure here loses nothing that matters.
void PutMeta(sqlite3* db, const std::string& key, const std::string& value);

}  // namespace scadas::memory
