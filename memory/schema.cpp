#include "schema.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <ctime>
#include <iterator>
#include <random>

#include "outbox_sql.hpp"

namespace scadas::memory {
namespace {

// Schema version 1, as the first scadas release wrote it. Never edited:
// later versions are migrations below, so every old file opens.
constexpr const char* kSchemaV1 = R"sql(
CREATE TABLE meta(key TEXT PRIMARY KEY, value TEXT NOT NULL);
CREATE TABLE scenes(
  id INTEGER PRIMARY KEY,
  time TEXT NOT NULL,
  session TEXT NOT NULL DEFAULT '',
  route TEXT NOT NULL DEFAULT '',
  edge TEXT NOT NULL DEFAULT '',
  lane INTEGER NOT NULL DEFAULT 0,
  pos_m REAL NOT NULL DEFAULT 0,
  road_type TEXT NOT NULL,
  weather TEXT NOT NULL,
  visibility_m REAL,
  traffic TEXT NOT NULL,
  light TEXT NOT NULL,
  description TEXT NOT NULL DEFAULT '',
  embedding BLOB NOT NULL,
  embedding_version INTEGER NOT NULL);
CREATE TABLE recommendations(
  id INTEGER PRIMARY KEY,
  scene_id INTEGER NOT NULL REFERENCES scenes(id),
  time TEXT NOT NULL,
  function TEXT,
  arguments TEXT,
  speed_mph REAL,
  reason TEXT NOT NULL DEFAULT '');
CREATE TABLE confirmations(
  id INTEGER PRIMARY KEY,
  recommendation_id INTEGER NOT NULL REFERENCES recommendations(id),
  time TEXT NOT NULL,
  decision TEXT NOT NULL CHECK (decision IN ('accepted', 'rejected', 'modified')),
  final_speed_mph REAL);
CREATE TABLE commands(
  id INTEGER PRIMARY KEY,
  recommendation_id INTEGER REFERENCES recommendations(id),
  time TEXT NOT NULL,
  function TEXT NOT NULL,
  arguments TEXT NOT NULL,
  ok INTEGER NOT NULL,
  error TEXT NOT NULL DEFAULT '');
CREATE INDEX recommendations_scene ON recommendations(scene_id);
CREATE INDEX confirmations_recommendation ON confirmations(recommendation_id);
)sql";

// Version 2: the map-anchor bucket (the "same place" lookup), the image
// descriptor kept apart from the embedding (so a new embedding version needs
// no frame), and indexes for the audit filters.
constexpr const char* kMigrateV1toV2 = R"sql(
ALTER TABLE scenes ADD COLUMN pos_bucket INTEGER NOT NULL DEFAULT 0;
UPDATE scenes SET pos_bucket = CAST(pos_m / 50 AS INTEGER);
ALTER TABLE scenes ADD COLUMN image_desc BLOB;
ALTER TABLE scenes ADD COLUMN image_desc_version INTEGER NOT NULL DEFAULT 0;
CREATE INDEX scenes_anchor ON scenes(edge, pos_bucket);
CREATE INDEX scenes_weather ON scenes(weather, time);
CREATE INDEX commands_recommendation ON commands(recommendation_id);
)sql";

// Version 3: the view signature (memory/view_signature.hpp), which lets a
// revisit reuse a stored scene's facts instead of calling vision.
constexpr const char* kMigrateV2toV3 = R"sql(
ALTER TABLE scenes ADD COLUMN view_sig BLOB;
ALTER TABLE scenes ADD COLUMN view_sig_version INTEGER NOT NULL DEFAULT 0;
)sql";

// Version 4: the anchor index also holds pos_m, so the same-place lookup is
// answered from the index alone (at 1M rows it read ~70 rows a query).
constexpr const char* kMigrateV3toV4 = R"sql(
DROP INDEX scenes_anchor;
CREATE INDEX scenes_anchor ON scenes(edge, pos_bucket, pos_m);
)sql";

// Version 5 (issue 18): drivers are first-class and the car keeps an outbox
// for fleet replication. Every scene names its driver and vehicle; rows from
// before belong to kDefaultDriver and to this database's vehicle id (put in
// meta just before this runs). The anchor index leads with the driver: every
// same-place lookup is now for one driver, and with driver and edge both
// equalities the bucket range still seeks, so the old index (without driver)
// would only cost writes. The outbox is backfilled from every existing row,
// scenes first, so an old database replicates completely. The two small
// tables keyed by text are WITHOUT ROWID: their key is the table (one page
// each, not two).
constexpr const char* kMigrateV4toV5 = R"sql(
ALTER TABLE scenes ADD COLUMN driver TEXT NOT NULL DEFAULT 'default';
ALTER TABLE scenes ADD COLUMN vehicle TEXT NOT NULL DEFAULT '';
UPDATE scenes SET vehicle = (SELECT value FROM meta WHERE key = 'vehicle_id');
DROP INDEX scenes_anchor;
CREATE INDEX scenes_driver_anchor ON scenes(driver, edge, pos_bucket, pos_m);
CREATE TABLE outbox(
  seq INTEGER PRIMARY KEY AUTOINCREMENT,
  kind TEXT NOT NULL,
  local_id INTEGER NOT NULL,
  vehicle TEXT NOT NULL,
  driver TEXT NOT NULL,
  payload TEXT NOT NULL);
CREATE TABLE replication(target TEXT PRIMARY KEY, acked_seq INTEGER NOT NULL) WITHOUT ROWID;
CREATE TABLE fleet_summaries(
  edge TEXT NOT NULL,
  pos_bucket INTEGER NOT NULL,
  weather TEXT NOT NULL,
  light TEXT NOT NULL,
  drivers INTEGER NOT NULL,
  median_mph REAL NOT NULL,
  p25_mph REAL NOT NULL,
  p75_mph REAL NOT NULL,
  updated TEXT NOT NULL,
  PRIMARY KEY(edge, pos_bucket, weather, light)) WITHOUT ROWID;
)sql";

// Version 6: the edges this car has stored scenes on, each with its newest
// scene, kept by a trigger on every scene insert (scenes are never deleted
// and their edge never changes). MemoryOutbox::KnownEdges ("the car's route,
// most recent first") sorts this table, one row an edge, instead of grouping
// every scene (at 1M scenes: 0.15 ms for 2,000 edges against 260-410 ms). No
// index on last_scene_id: it would make the sort free but cost every scene
// insert, on the turn's path, ~30 us (25% of a bare insert); without it the
// trigger adds ~8 us.
constexpr const char* kMigrateV5toV6 = R"sql(
CREATE TABLE scene_edges(edge TEXT PRIMARY KEY, last_scene_id INTEGER NOT NULL) WITHOUT ROWID;
INSERT INTO scene_edges(edge, last_scene_id)
  SELECT edge, MAX(id) FROM scenes WHERE edge <> '' GROUP BY edge;
CREATE TRIGGER scenes_edge_seen AFTER INSERT ON scenes WHEN new.edge <> ''
BEGIN
  INSERT INTO scene_edges(edge, last_scene_id) VALUES(new.edge, new.id)
    ON CONFLICT(edge) DO UPDATE SET last_scene_id = max(last_scene_id, excluded.last_scene_id);
END;
)sql";

// The v5 migration with its backfill (built from the same SQL the Record*
// calls use for one row).
std::string MigrateV4toV5() {
  std::string sql = kMigrateV4toV5;
  const std::string vehicle = "(SELECT value FROM meta WHERE key = 'vehicle_id')";
  const std::string driver = std::string("'") + kDefaultDriver + "'";
  for (OutboxKind k : {OutboxKind::kScene, OutboxKind::kRecommendation, OutboxKind::kDecision,
                       OutboxKind::kCommand}) {
    sql += OutboxInsertSql(k, "1", driver, vehicle) + ";\n";
  }
  return sql;
}

struct Migration {
  int to_version;
  const char* sql;
  std::string (*build)();  // for a migration whose SQL is assembled (sql is null)
};
constexpr Migration kMigrations[] = {{1, kSchemaV1, nullptr},      {2, kMigrateV1toV2, nullptr},
                                     {3, kMigrateV2toV3, nullptr}, {4, kMigrateV3toV4, nullptr},
                                     {5, nullptr, MigrateV4toV5},  {6, kMigrateV5toV6, nullptr}};
static_assert(std::size(kMigrations) == kSceneMemorySchemaVersion);

// 16 hex digits: unique enough to key one car's rows in a fleet.
std::string RandomVehicleId() {
  std::random_device rd;
  std::uniform_int_distribution<unsigned> nibble(0, 15);
  std::string id;
  for (int i = 0; i < 16; ++i) id += "0123456789abcdef"[nibble(rd)];
  return id;
}

// The vehicle id the database's rows default to, set once (before the
// migration to version 5, which stamps the old rows with it).
Status PutVehicleId(sqlite3* db, const std::string& given, const std::string& path) {
  Stmt st(db, "INSERT OR IGNORE INTO meta(key, value) VALUES('vehicle_id', ?)");
  if (!st.ok()) return SqliteStatus(st.prepare_rc(), db, "setting the vehicle id", path);
  st.Bind(1, given.empty() ? RandomVehicleId() : given);
  int rc = st.Step();
  if (rc != SQLITE_DONE) return SqliteStatus(rc, db, "setting the vehicle id", path);
  return Status::Ok();
}

// Pragmas of a writable connection.
Status Configure(sqlite3* db, const SceneMemoryOptions& options, const std::string& path) {
  Stmt wal(db, "PRAGMA journal_mode=WAL");
  int rc = wal.ok() ? wal.Step() : wal.prepare_rc();
  if (rc != SQLITE_ROW) return SqliteStatus(rc, db, "switching to WAL", path);
  // Reads through a memory map (up to SQLite's 2 GB cap) rather than a
  // pread and a copy per page: a lookup at 1M rows reads ~50 pages
  // scattered over the file, and on this VM each syscall is dear.
  if (Status s = Exec(db,
                      "PRAGMA synchronous=NORMAL; PRAGMA foreign_keys=ON; "
                      "PRAGMA cache_size=-16384; PRAGMA mmap_size=2147418112",
                      "configuring", path);
      !s.ok()) {
    return s;
  }
  if (options.max_page_count > 0) {
    std::string sql = "PRAGMA max_page_count=" + std::to_string(options.max_page_count);
    return Exec(db, sql.c_str(), "capping the size", path);
  }
  return Status::Ok();
}

// All steps in one transaction: a failed migration leaves the old version.
Status Migrate(sqlite3* db, long long from_version, const std::string& vehicle,
               const std::string& path) {
  if (Status s = Exec(db, "BEGIN IMMEDIATE", "upgrading the schema", path); !s.ok()) return s;
  for (const Migration& m : kMigrations) {
    if (m.to_version <= from_version) continue;
    const std::string what = "upgrading the schema to version " + std::to_string(m.to_version);
    Status s = m.to_version == 5 ? PutVehicleId(db, vehicle, path) : Status::Ok();
    if (s.ok()) s = Exec(db, m.sql != nullptr ? m.sql : m.build().c_str(), what, path);
    if (s.ok()) {
      std::string v = "PRAGMA user_version=" + std::to_string(m.to_version);
      s = Exec(db, v.c_str(), "upgrading the schema", path);
    }
    if (!s.ok()) {
      Exec(db, "ROLLBACK", "rolling back", path);
      return s;
    }
  }
  return Exec(db, "COMMIT", "upgrading the schema", path);
}

}  // namespace

Status CheckAndMigrate(sqlite3* db, const SceneMemoryOptions& options, const std::string& path) {
  // A read first: a file that is not a database fails here, before any write.
  Result<long long> tables =
      QueryInt(db, "SELECT count(*) FROM sqlite_master", "reading the memory", path);
  if (!tables.ok()) return tables.status();
  Result<long long> version = QueryInt(db, "PRAGMA user_version", "reading the memory", path);
  if (!version.ok()) return version.status();
  if (*version == 0 && *tables > 0) {
    return Status::InvalidArgument(path +
                                   " is an SQLite database but not a scadas memory database; "
                                   "it was left untouched: pass another --memory");
  }
  if (*version > kSceneMemorySchemaVersion) {
    return Status::FailedPrecondition(path + " was written by a newer scadas (schema version " +
                                      std::to_string(*version) + ", this one knows " +
                                      std::to_string(kSceneMemorySchemaVersion) + ")");
  }
  if (!options.read_only) {
    if (Status s = Configure(db, options, path); !s.ok()) return s;
  }
  if (*version == kSceneMemorySchemaVersion) return Status::Ok();
  if (options.read_only) {
    return Status::FailedPrecondition(
        path + " needs a schema upgrade (version " + std::to_string(*version) + " to " +
        std::to_string(kSceneMemorySchemaVersion) + "), which a read-only open cannot do");
  }
  return Migrate(db, *version, options.vehicle, path);
}

long long PosBucket(double pos_m) {
  return static_cast<long long>(std::floor(std::max(0.0, pos_m) / kPositionBucketM));
}

SceneFacts FactsFromRow(const Stmt& s, int road, int weather, int vis, int traffic, int light) {
  SceneFacts f;
  ParseRoadType(s.Text(road), &f.road_type);
  ParseWeather(s.Text(weather), &f.weather);
  f.visibility_m = s.OptDouble(vis);
  ParseTraffic(s.Text(traffic), &f.traffic);
  ParseLight(s.Text(light), &f.light);
  return f;
}

std::string IsoNow() {
  auto now = std::chrono::system_clock::now();
  std::time_t t = std::chrono::system_clock::to_time_t(now);
  long long ms =
      std::chrono::duration_cast<std::chrono::milliseconds>(now.time_since_epoch()).count() % 1000;
  std::tm tm{};
  gmtime_r(&t, &tm);
  char buf[40];
  std::strftime(buf, sizeof buf, "%Y-%m-%dT%H:%M:%S", &tm);
  char out[48];
  std::snprintf(out, sizeof out, "%s.%03lldZ", buf, ms);
  return out;
}

std::optional<std::string> GetMeta(sqlite3* db, const std::string& key) {
  Stmt st(db, "SELECT value FROM meta WHERE key = ?");
  if (!st.ok()) return std::nullopt;
  st.Bind(1, key);
  if (st.Step() != SQLITE_ROW) return std::nullopt;
  return st.Text(0);
}

void PutMeta(sqlite3* db, const std::string& key, const std::string& value) {
  Stmt st(db, "INSERT OR REPLACE INTO meta(key, value) VALUES(?, ?)");
  if (!st.ok()) return;
  st.Bind(1, key);
  st.Bind(2, value);
  st.Step();
}

}  // namespace scadas::memory
