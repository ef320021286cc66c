// Storing what the agent saw, recommended and was told, and reading it back
// as the driver's history (Audit) and the memory's figures (Stats).
#include <filesystem>
#include <system_error>

#include "embedding.hpp"
#include "outbox_sql.hpp"
#include "schema.hpp"
#include "sqlite_scene_memory.hpp"
#include "view_signature.hpp"

namespace scadas::memory {
namespace {

long long FileSize(const std::string& p) {
  std::error_code ec;
  auto s = std::filesystem::file_size(p, ec);
  return ec ? 0 : static_cast<long long>(s);
}

void BindFloats(Stmt& st, int i, const std::optional<std::vector<float>>& v, int version) {
  if (v) {
    st.BindBlob(i, v->data(), static_cast<int>(v->size() * sizeof(float)));
    st.Bind(i + 1, version);
  } else {
    st.BindNull(i);
    st.Bind(i + 1, 0);
  }
}

// The outbox INSERT for one row of `kind` (?1 its id; ?2 / ?3 the driver and
// vehicle of a command with no recommendation), built once per kind.
const std::string& OutboxRowSql(OutboxKind kind) {
  static const std::string sql[] = {
      OutboxInsertSql(OutboxKind::kScene, "s.id = ?1", "?2", "?3"),
      OutboxInsertSql(OutboxKind::kRecommendation, "r.id = ?1", "?2", "?3"),
      OutboxInsertSql(OutboxKind::kDecision, "c.id = ?1", "?2", "?3"),
      OutboxInsertSql(OutboxKind::kCommand, "m.id = ?1", "?2", "?3")};
  return sql[static_cast<int>(kind)];
}

}  // namespace

Status SqliteSceneMemory::AppendOutbox(OutboxKind kind, long long id, const std::string& what) {
  // Prepared once a kind: it runs on every write, and its joins and
  // json_object make preparing it cost as much as running it.
  std::unique_ptr<Stmt>& slot = outbox_[static_cast<int>(kind)];
  if (Status s = PrepareOnce(db_, &slot, OutboxRowSql(kind).c_str(), what, path_); !s.ok())
    return s;
  Stmt& st = *slot;
  st.Reset();
  st.Bind(1, id);
  if (kind == OutboxKind::kCommand) {
    st.Bind(2, options_.driver);
    st.Bind(3, Vehicle());
  }
  int rc = st.Step();
  st.Reset();
  if (rc != SQLITE_DONE) return SqliteStatus(rc, db_, what, path_);
  if (sqlite3_changes(db_) != 1) return Status::Internal(what + ": its outbox row was not written");
  return Status::Ok();
}

std::string SqliteSceneMemory::Now() const {
  return options_.fixed_time.empty() ? IsoNow() : options_.fixed_time;
}

Status SqliteSceneMemory::Writable() const {
  if (options_.read_only) {
    return Status::FailedPrecondition("the memory database " + path_ + " was opened read-only");
  }
  return Status::Ok();
}

Result<long long> SqliteSceneMemory::RecordScene(const SceneObservation& scene) {
  if (!scene.frame) return InsertScene(scene, std::nullopt);
  const FrameFeatureSet& f = frame_features_.Of(*scene.frame);
  return InsertScene(scene, f.descriptor, f.signature);
}

Result<long long> SqliteSceneMemory::InsertScene(const SceneObservation& scene,
                                                 const std::optional<std::vector<float>>& desc,
                                                 const std::optional<std::vector<float>>& sig) {
  if (Status s = Writable(); !s.ok()) return s;
  std::vector<float> e = Combine(scene.facts, desc);
  WriteTransaction txn(db_, "storing a scene", path_);
  if (!txn.begun().ok()) return txn.begun();
  Stmt st(db_,
          "INSERT INTO scenes(time, session, route, edge, lane, pos_m, pos_bucket, road_type, "
          "weather, visibility_m, traffic, light, description, embedding, embedding_version, "
          "image_desc, image_desc_version, view_sig, view_sig_version, driver, vehicle) "
          "VALUES(?,?,?,?,?,?,?,?,?,?,?,?,?,?,?,?,?,?,?,?,?)");
  if (!st.ok()) return SqliteStatus(st.prepare_rc(), db_, "storing a scene", path_);
  const Telemetry& t = scene.telemetry;
  const SceneFacts& f = scene.facts;
  st.Bind(1, Now());
  st.Bind(2, scene.session.empty() ? options_.session : scene.session);
  st.Bind(3, scene.route);
  st.Bind(4, t.edge);
  st.Bind(5, t.lane);
  st.Bind(6, t.pos_m);
  st.Bind(7, PosBucket(t.pos_m));
  st.Bind(8, std::string(ToString(f.road_type)));
  st.Bind(9, std::string(ToString(f.weather)));
  st.Bind(10, f.visibility_m);
  st.Bind(11, std::string(ToString(f.traffic)));
  st.Bind(12, std::string(ToString(f.light)));
  st.Bind(13, scene.description);
  st.BindBlob(14, e.data(), static_cast<int>(e.size() * sizeof(float)));
  st.Bind(15, kEmbeddingVersion);
  BindFloats(st, 16, desc, kImageDescriptorVersion);
  BindFloats(st, 18, sig, kViewSignatureVersion);
  st.Bind(20, options_.driver);
  st.Bind(21, Vehicle());
  int rc = st.Step();
  if (rc != SQLITE_DONE) return SqliteStatus(rc, db_, "storing a scene", path_);
  long long id = sqlite3_last_insert_rowid(db_);
  if (Status s = AppendOutbox(OutboxKind::kScene, id, "storing a scene"); !s.ok()) return s;
  if (Status s = txn.Commit(); !s.ok()) return s;
  // Into the index once stored: a rolled-back row must not be findable.
  if (Status s = index_.Add(id, e); !s.ok()) return s;
  return id;
}

Result<long long> SqliteSceneMemory::RecordRecommendation(long long scene_id,
                                                          std::optional<FunctionCall> proposal,
                                                          std::optional<double> speed_mph,
                                                          const std::string& reason) {
  if (Status s = Writable(); !s.ok()) return s;
  WriteTransaction txn(db_, "storing a recommendation", path_);
  if (!txn.begun().ok()) return txn.begun();
  Stmt st(db_,
          "INSERT INTO recommendations(scene_id, time, function, arguments, speed_mph, reason) "
          "VALUES(?,?,?,?,?,?)");
  if (!st.ok()) return SqliteStatus(st.prepare_rc(), db_, "storing a recommendation", path_);
  st.Bind(1, scene_id);
  st.Bind(2, Now());
  if (proposal) {
    st.Bind(3, proposal->name);
    st.Bind(4, proposal->arguments.dump());
    if (!speed_mph && proposal->arguments.contains("speed")) {
      speed_mph = proposal->arguments["speed"].get<double>();
    }
  } else {
    st.BindNull(3);
    st.BindNull(4);
  }
  st.Bind(5, speed_mph);
  st.Bind(6, reason);
  int rc = st.Step();
  if (rc != SQLITE_DONE) return SqliteStatus(rc, db_, "storing a recommendation", path_);
  long long id = sqlite3_last_insert_rowid(db_);
  if (Status s = AppendOutbox(OutboxKind::kRecommendation, id, "storing a recommendation"); !s.ok())
    return s;
  if (Status s = txn.Commit(); !s.ok()) return s;
  return id;
}

Status SqliteSceneMemory::RecordDecision(long long recommendation_id, DriverDecision decision,
                                         std::optional<double> final_mph) {
  if (Status s = Writable(); !s.ok()) return s;
  FullSync sync(db_);
  WriteTransaction txn(db_, "storing your decision", path_);
  if (!txn.begun().ok()) return txn.begun();
  Stmt st(db_,
          "INSERT INTO confirmations(recommendation_id, time, decision, final_speed_mph) "
          "VALUES(?,?,?,?)");
  if (!st.ok()) return SqliteStatus(st.prepare_rc(), db_, "storing your decision", path_);
  st.Bind(1, recommendation_id);
  st.Bind(2, Now());
  st.Bind(3, std::string(ToString(decision)));
  st.Bind(4, decision == DriverDecision::kRejected ? std::nullopt : final_mph);
  int rc = st.Step();
  if (rc != SQLITE_DONE) return SqliteStatus(rc, db_, "storing your decision", path_);
  if (Status s = AppendOutbox(OutboxKind::kDecision, sqlite3_last_insert_rowid(db_),
                              "storing your decision");
      !s.ok())
    return s;
  return txn.Commit();
}

Status SqliteSceneMemory::RecordCommand(std::optional<long long> recommendation_id,
                                        const CommandResult& c) {
  if (Status s = Writable(); !s.ok()) return s;
  FullSync sync(db_);
  WriteTransaction txn(db_, "storing a command", path_);
  if (!txn.begun().ok()) return txn.begun();
  Stmt st(db_,
          "INSERT INTO commands(recommendation_id, time, function, arguments, ok, error) "
          "VALUES(?,?,?,?,?,?)");
  if (!st.ok()) return SqliteStatus(st.prepare_rc(), db_, "storing a command", path_);
  if (recommendation_id) {
    st.Bind(1, *recommendation_id);
  } else {
    st.BindNull(1);
  }
  st.Bind(2, Now());
  st.Bind(3, c.call.name);
  st.Bind(4, c.call.arguments.dump());
  st.Bind(5, c.ok ? 1 : 0);
  st.Bind(6, c.error);
  int rc = st.Step();
  if (rc != SQLITE_DONE) return SqliteStatus(rc, db_, "storing a command", path_);
  if (Status s =
          AppendOutbox(OutboxKind::kCommand, sqlite3_last_insert_rowid(db_), "storing a command");
      !s.ok())
    return s;
  return txn.Commit();
}

Result<std::vector<AuditEntry>> SqliteSceneMemory::Audit(const AuditFilter& f) {
  std::string sql =
      "SELECT s.id, r.id, s.time, s.session, s.edge, s.lane, s.pos_m, s.road_type, s.weather, "
      "s.visibility_m, s.traffic, s.light, r.speed_mph, c.decision, c.final_speed_mph, "
      "EXISTS(SELECT 1 FROM commands m WHERE m.recommendation_id = r.id AND m.ok = 1), "
      "s.driver "
      "FROM recommendations r JOIN scenes s ON s.id = r.scene_id "
      "LEFT JOIN confirmations c ON c.id = "
      "  (SELECT MAX(c2.id) FROM confirmations c2 WHERE c2.recommendation_id = r.id) "
      "WHERE (?1 IS NULL OR s.weather = ?1) AND (?2 IS NULL OR s.road_type = ?2) "
      "AND (?3 IS NULL OR s.time >= ?3) AND (?5 IS NULL OR s.edge = ?5) AND s.driver = ?6 ";
  if (f.decided_only) sql += "AND c.id IS NOT NULL ";
  sql += "ORDER BY r.id DESC LIMIT ?4";
  Stmt st(db_, sql.c_str());
  if (!st.ok()) return SqliteStatus(st.prepare_rc(), db_, "reading your history", path_);
  if (f.weather) st.Bind(1, std::string(ToString(*f.weather)));
  if (f.road) st.Bind(2, std::string(ToString(*f.road)));
  st.Bind(3, f.since);
  st.Bind(4, static_cast<long long>(f.limit));
  st.Bind(5, f.edge);
  st.Bind(6, options_.driver);
  std::vector<AuditEntry> out;
  int rc;
  while ((rc = st.Step()) == SQLITE_ROW) {
    AuditEntry e;
    e.scene_id = st.Int(0);
    e.recommendation_id = st.Int(1);
    e.when = st.Text(2);
    e.session = st.Text(3);
    e.edge = st.Text(4);
    e.lane = static_cast<int>(st.Int(5));
    e.pos_m = st.Double(6);
    e.facts = FactsFromRow(st, 7, 8, 9, 10, 11);
    e.recommended_mph = st.OptDouble(12);
    e.decision = st.Text(13);
    e.final_mph = st.OptDouble(14);
    e.executed = st.Int(15) != 0;
    e.driver = st.Text(16);
    out.push_back(std::move(e));
  }
  if (rc != SQLITE_DONE) return SqliteStatus(rc, db_, "reading your history", path_);
  return out;
}

Result<MemoryStats> SqliteSceneMemory::Stats() {
  MemoryStats s;
  const char* tables[] = {"scenes", "recommendations", "confirmations", "commands"};
  long long* counts[] = {&s.scenes, &s.recommendations, &s.confirmations, &s.commands};
  for (int i = 0; i < 4; ++i) {
    Result<long long> n = QueryInt(db_, std::string("SELECT count(*) FROM ") + tables[i],
                                   "reading the memory", path_);
    if (!n.ok()) return n.status();
    *counts[i] = *n;
  }
  Result<long long> drivers =
      QueryInt(db_, "SELECT count(DISTINCT driver) FROM scenes", "reading the memory", path_);
  if (!drivers.ok()) return drivers.status();
  s.drivers = *drivers;
  // Behind the slowest target; nothing is pending for a car that replicates nowhere.
  Result<long long> pending = QueryInt(
      db_,
      "SELECT CASE WHEN (SELECT count(*) FROM replication) = 0 THEN 0 ELSE "
      "(SELECT count(*) FROM outbox WHERE seq > (SELECT MIN(acked_seq) FROM replication)) END",
      "reading the memory", path_);
  if (!pending.ok()) return pending.status();
  s.outbox_pending = *pending;
  s.vehicle_id = GetMeta(db_, "vehicle_id").value_or("");
  s.index_kind = index_.kind_name();
  s.index_rows = index_.rows();
  s.db_bytes = FileSize(path_) + FileSize(path_ + "-wal");
  s.index_bytes = FileSize(index_path_);
  // The meta table, else this process's own rebuild (a read-only open
  // writes no meta).
  const RebuildRecord& rebuilt = index_.last_rebuild();
  s.last_rebuild = GetMeta(db_, "last_rebuild").value_or(rebuilt.when);
  s.last_rebuild_ms =
      std::atof(GetMeta(db_, "last_rebuild_ms").value_or(std::to_string(rebuilt.ms)).c_str());
  s.last_rebuild_reason = GetMeta(db_, "last_rebuild_reason").value_or(rebuilt.reason);
  s.schema_version = kSceneMemorySchemaVersion;
  s.embedding_version = kEmbeddingVersion;
  s.path = path_;
  s.index_path = index_path_;
  return s;
}

}  // namespace scadas::memory
