// MemoryOutbox on its own SQLite connection to the memory database: the
// replicator's reads and cursor writes never share the turn's connection.
#include "scadas/memory/memory_outbox.hpp"

#include <sqlite3.h>

#include "scadas/memory/scene_memory.hpp"
#include "sqlite_db.hpp"

namespace scadas {

std::string_view ToString(OutboxKind kind) {
  switch (kind) {
    case OutboxKind::kScene:
      return "scene";
    case OutboxKind::kRecommendation:
      return "recommendation";
    case OutboxKind::kDecision:
      return "decision";
    case OutboxKind::kCommand:
      return "command";
  }
  return "scene";
}

namespace memory {
namespace {

bool ParseOutboxKind(const std::string& s, OutboxKind* kind) {
  for (OutboxKind k : {OutboxKind::kScene, OutboxKind::kRecommendation, OutboxKind::kDecision,
                       OutboxKind::kCommand}) {
    if (s == ToString(k)) {
      *kind = k;
      return true;
    }
  }
  return false;
}

class SqliteMemoryOutbox final : public MemoryOutbox {
 public:
  SqliteMemoryOutbox(sqlite3* db, std::string path) : db_(db), path_(std::move(path)) {}
  ~SqliteMemoryOutbox() override { sqlite3_close(db_); }

  Result<std::vector<OutboxRow>> Read(long long after_seq, int limit) override {
    Stmt st(db_,
            "SELECT seq, kind, local_id, vehicle, driver, payload FROM outbox WHERE seq > ? "
            "ORDER BY seq LIMIT ?");
    if (!st.ok()) return SqliteStatus(st.prepare_rc(), db_, "reading the outbox", path_);
    st.Bind(1, after_seq);
    st.Bind(2, static_cast<long long>(limit));
    std::vector<OutboxRow> rows;
    int rc;
    while ((rc = st.Step()) == SQLITE_ROW) {
      OutboxRow r;
      r.seq = st.Int(0);
      if (!ParseOutboxKind(st.Text(1), &r.kind)) {
        return Status::Internal(path_ + ": outbox row " + std::to_string(r.seq) +
                                " has an unknown kind " + st.Text(1));
      }
      r.local_id = st.Int(2);
      r.vehicle = st.Text(3);
      r.driver = st.Text(4);
      r.payload = st.Text(5);
      rows.push_back(std::move(r));
    }
    if (rc != SQLITE_DONE) return SqliteStatus(rc, db_, "reading the outbox", path_);
    return rows;
  }

  Result<long long> ReplicatedThrough(const std::string& target) override {
    Stmt st(db_, "SELECT acked_seq FROM replication WHERE target = ?");
    if (!st.ok()) return SqliteStatus(st.prepare_rc(), db_, "reading the replication mark", path_);
    st.Bind(1, target);
    int rc = st.Step();
    if (rc == SQLITE_DONE) return 0LL;
    if (rc != SQLITE_ROW) return SqliteStatus(rc, db_, "reading the replication mark", path_);
    return st.Int(0);
  }

  Status MarkReplicated(const std::string& target, long long seq) override {
    // Only forward: a late acknowledgement of an older batch must not make
    // the replicator re-send (harmless) or, worse, look behind to Stats.
    Stmt st(db_,
            "INSERT INTO replication(target, acked_seq) VALUES(?1, ?2) "
            "ON CONFLICT(target) DO UPDATE SET acked_seq = max(acked_seq, excluded.acked_seq)");
    if (!st.ok()) return SqliteStatus(st.prepare_rc(), db_, "recording replication", path_);
    st.Bind(1, target);
    st.Bind(2, seq);
    int rc = st.Step();
    if (rc != SQLITE_DONE) return SqliteStatus(rc, db_, "recording replication", path_);
    return Status::Ok();
  }

  Result<long long> LastSeq() override {
    return QueryInt(db_, "SELECT COALESCE(MAX(seq), 0) FROM outbox", "reading the outbox", path_);
  }

  // One row an edge (schema 6's scene_edges, kept by a trigger), not a scan
  // of every scene: this runs on the replicator's thread every pull.
  Result<std::vector<std::string>> KnownEdges(int limit) override {
    Stmt st(db_, "SELECT edge FROM scene_edges ORDER BY last_scene_id DESC LIMIT ?");
    if (!st.ok()) return SqliteStatus(st.prepare_rc(), db_, "reading the route", path_);
    st.Bind(1, static_cast<long long>(limit));
    std::vector<std::string> edges;
    int rc;
    while ((rc = st.Step()) == SQLITE_ROW) edges.push_back(st.Text(0));
    if (rc != SQLITE_DONE) return SqliteStatus(rc, db_, "reading the route", path_);
    return edges;
  }

  Status StoreFleetSummaries(const std::vector<std::string>& edges,
                             const std::vector<FleetPlaceSummary>& summaries) override {
    const std::string what = "storing the fleet's summaries";
    WriteTransaction txn(db_, what, path_);
    if (!txn.begun().ok()) return txn.begun();
    // Whatever the fleet no longer reports for these edges is dropped, then
    // what it does report is written back.
    Stmt drop(db_, "DELETE FROM fleet_summaries WHERE edge = ?");
    if (!drop.ok()) return SqliteStatus(drop.prepare_rc(), db_, what, path_);
    for (const std::string& e : edges) {
      drop.Reset();
      drop.Bind(1, e);
      if (int rc = drop.Step(); rc != SQLITE_DONE) return SqliteStatus(rc, db_, what, path_);
    }
    Stmt put(db_,
             "INSERT OR REPLACE INTO fleet_summaries(edge, pos_bucket, weather, light, drivers, "
             "median_mph, p25_mph, p75_mph, updated) VALUES(?,?,?,?,?,?,?,?,?)");
    if (!put.ok()) return SqliteStatus(put.prepare_rc(), db_, what, path_);
    for (const FleetPlaceSummary& f : summaries) {
      put.Reset();
      put.Bind(1, f.edge);
      put.Bind(2, f.pos_bucket);
      put.Bind(3, std::string(ToString(f.weather)));
      put.Bind(4, std::string(ToString(f.light)));
      put.Bind(5, f.drivers);
      put.Bind(6, f.median_mph);
      put.Bind(7, f.p25_mph);
      put.Bind(8, f.p75_mph);
      put.Bind(9, f.updated);
      if (int rc = put.Step(); rc != SQLITE_DONE) return SqliteStatus(rc, db_, what, path_);
    }
    return txn.Commit();
  }

 private:
  sqlite3* db_;
  std::string path_;
};

}  // namespace
}  // namespace memory

Result<std::unique_ptr<MemoryOutbox>> MemoryOutbox::Open(const std::string& path) {
  sqlite3* db = nullptr;
  int rc = sqlite3_open_v2(path.c_str(), &db, SQLITE_OPEN_READWRITE | SQLITE_OPEN_NOMUTEX, nullptr);
  if (rc != SQLITE_OK) {
    Status s = memory::SqliteStatus(rc, db, "opening the outbox of", path);
    sqlite3_close(db);
    return s;
  }
  auto outbox = std::make_unique<memory::SqliteMemoryOutbox>(db, path);
  sqlite3_busy_timeout(db, 5000);
  Result<long long> version =
      memory::QueryInt(db, "PRAGMA user_version", "opening the outbox of", path);
  if (!version.ok()) return version.status();
  if (*version < kSceneMemorySchemaVersion) {
    // Before 5 there is no outbox; 5 lacks the edge list KnownEdges reads.
    return Status::FailedPrecondition(path + " has no outbox yet (schema version " +
                                      std::to_string(*version) + ", this scadas needs " +
                                      std::to_string(kSceneMemorySchemaVersion) +
                                      "): open it with scadas once to upgrade it");
  }
  if (Status s = memory::Exec(db, "PRAGMA journal_mode=WAL; PRAGMA synchronous=NORMAL",
                              "opening the outbox of", path);
      !s.ok())
    return s;
  return std::unique_ptr<MemoryOutbox>(std::move(outbox));
}

}  // namespace scadas
