// SceneMemory on SQLite (the truth) and faiss (a cache of the embeddings).
#include "scadas/memory/scene_memory.hpp"

#include <malloc.h>
#include <sqlite3.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <ctime>
#include <filesystem>
#include <map>
#include <nlohmann/json.hpp>
#include <numbers>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <system_error>
#include <thread>
#include <unordered_set>

#include "embedding.hpp"
#include "frame_features.hpp"
#include "sqlite_db.hpp"
#include "vector_index.hpp"
#include "view_signature.hpp"

namespace scadas {

using memory::SqliteStatus;
using memory::Stmt;
using memory::VectorIndex;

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

struct Migration {
  int to_version;
  const char* sql;
};
constexpr Migration kMigrations[] = {
    {1, kSchemaV1}, {2, kMigrateV1toV2}, {3, kMigrateV2toV3}, {4, kMigrateV3toV4}};
static_assert(std::size(kMigrations) == kSceneMemorySchemaVersion);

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

long long PosBucket(double pos_m) {
  return static_cast<long long>(std::floor(std::max(0.0, pos_m) / kPositionBucketM));
}

long long FileSize(const std::string& p) {
  std::error_code ec;
  auto s = std::filesystem::file_size(p, ec);
  return ec ? 0 : static_cast<long long>(s);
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

class SqliteSceneMemory final : public SceneMemory {
 public:
  SqliteSceneMemory(SceneMemoryOptions options, std::string path, sqlite3* db)
      : options_(std::move(options)),
        path_(std::move(path)),
        index_path_(IndexPathFor(path_)),
        db_(db) {}

  ~SqliteSceneMemory() override {
    // A few pending rows are not worth rewriting a big HNSW index for: the
    // next Open() catches them up from SQLite. A flat index is cheap to save.
    bool small = index_ && index_->kind() == VectorIndex::Kind::kFlat;
    if (dirty_ || (small && !pending_ids_.empty())) SaveIndex();
    anchor_.reset();
    same_view_.reset();
    recall_row_.reset();
    decision_row_.reset();
    sqlite3_close(db_);
  }

  Status Init() {
    if (Status s = CheckAndMigrate(); !s.ok()) return s;
    return LoadOrRebuildIndex();
  }

  Result<long long> RecordScene(const SceneObservation& scene) override {
    if (!scene.frame) return InsertScene(scene, std::nullopt);
    const memory::FrameFeatureSet& f = frame_features_.Of(*scene.frame);
    return InsertScene(scene, f.descriptor, f.signature);
  }

  // The part of RecordScene after the frame is described (the bench feeds
  // synthetic descriptors here).
  Result<long long> InsertScene(const SceneObservation& scene,
                                const std::optional<std::vector<float>>& desc,
                                const std::optional<std::vector<float>>& sig = std::nullopt) {
    if (Status s = Writable(); !s.ok()) return s;
    std::vector<float> e = memory::Combine(scene.facts, desc);
    Stmt st(db_,
            "INSERT INTO scenes(time, session, route, edge, lane, pos_m, pos_bucket, road_type, "
            "weather, "
            "visibility_m, traffic, light, description, embedding, embedding_version, image_desc, "
            "image_desc_version, view_sig, view_sig_version) "
            "VALUES(?,?,?,?,?,?,?,?,?,?,?,?,?,?,?,?,?,?,?)");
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
    if (desc) {
      st.BindBlob(16, desc->data(), static_cast<int>(desc->size() * sizeof(float)));
      st.Bind(17, kImageDescriptorVersion);
    } else {
      st.BindNull(16);
      st.Bind(17, 0);
    }
    if (sig) {
      st.BindBlob(18, sig->data(), static_cast<int>(sig->size() * sizeof(float)));
      st.Bind(19, memory::kViewSignatureVersion);
    } else {
      st.BindNull(18);
      st.Bind(19, 0);
    }
    int rc = st.Step();
    if (rc != SQLITE_DONE) return SqliteStatus(rc, db_, "storing a scene", path_);
    long long id = sqlite3_last_insert_rowid(db_);
    pending_ids_.push_back(id);
    pending_set_.insert(id);
    pending_.insert(pending_.end(), e.begin(), e.end());
    if (!defer_index_) {
      if (Status s = MaybeFlush(); !s.ok()) return s;
    }
    return id;
  }

  Result<long long> RecordRecommendation(long long scene_id, std::optional<FunctionCall> proposal,
                                         std::optional<double> speed_mph,
                                         const std::string& reason) override {
    if (Status s = Writable(); !s.ok()) return s;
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
    return static_cast<long long>(sqlite3_last_insert_rowid(db_));
  }

  Status RecordDecision(long long recommendation_id, DriverDecision decision,
                        std::optional<double> final_mph) override {
    if (Status s = Writable(); !s.ok()) return s;
    FullSync sync(db_);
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
    return Status::Ok();
  }

  Status RecordCommand(std::optional<long long> recommendation_id,
                       const CommandResult& c) override {
    if (Status s = Writable(); !s.ok()) return s;
    FullSync sync(db_);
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
    return Status::Ok();
  }

  Result<std::vector<MemoryHit>> Recall(const SceneObservation& now, int k) override {
    if (!now.frame) return RecallDescribed(now, std::nullopt, k);
    return RecallDescribed(now, frame_features_.Of(*now.frame).descriptor, k);
  }

  // The part of Recall after the frame is described (the bench feeds
  // synthetic descriptors here, after describing a real frame for its cost).
  Result<std::vector<MemoryHit>> RecallDescribed(const SceneObservation& now,
                                                 const std::optional<std::vector<float>>& desc,
                                                 int k) {
    if (k <= 0) return std::vector<MemoryHit>{};
    ReadTransaction txn(db_);  // one snapshot and one lock for all the reads below
    if (Status s = CatchUp(); !s.ok()) return s;
    std::vector<float> q = memory::Combine(now.facts, desc);
    std::map<long long, MemoryHit> found;
    std::map<long long, double> place_distance;

    // The map anchor first: the same place is a lookup, not a guess. The
    // index (edge, pos_bucket, pos_m) answers it without reading the rows.
    if (!now.telemetry.edge.empty()) {
      if (!anchor_) {
        anchor_ = std::make_unique<Stmt>(
            db_,
            "SELECT id, pos_m FROM scenes WHERE edge = ? AND pos_bucket BETWEEN ? AND ? "
            "ORDER BY id DESC LIMIT 200");
      }
      Stmt& st = *anchor_;
      if (!st.ok()) return SqliteStatus(st.prepare_rc(), db_, "looking up this place", path_);
      st.Reset();
      long long b = PosBucket(now.telemetry.pos_m);
      st.Bind(1, now.telemetry.edge);
      st.Bind(2, b - 1);
      st.Bind(3, b + 1);
      int rc;
      while ((rc = st.Step()) == SQLITE_ROW) {
        double d = std::abs(st.Double(1) - now.telemetry.pos_m);
        if (d <= kSamePlaceRadiusM) place_distance[st.Int(0)] = d;
      }
      if (rc != SQLITE_DONE) return SqliteStatus(rc, db_, "looking up this place", path_);
    }
    // Then likeness: the index's best, and rows not in faiss yet (fewer than
    // kAddBatch, scored exactly), each scored from its vector in memory.
    const size_t dim = static_cast<size_t>(EmbeddingDim());
    const int want = std::max(k * 4, 40);
    std::vector<std::pair<double, long long>> others;  // (similarity, id), not at this place
    auto consider = [&](long long id, const float* v) {
      if (place_distance.count(id)) return;
      others.emplace_back(memory::SimilarityOf(q.data(), v), id);
    };
    if (index_) {
      std::vector<int64_t> nn;
      std::vector<float> scores, vectors;
      if (Status s = index_->Search(q.data(), want, &nn, &scores, &vectors); !s.ok()) return s;
      for (size_t i = 0; i < nn.size(); ++i) consider(nn[i], vectors.data() + i * dim);
    }
    if (!pending_ids_.empty()) {
      std::vector<std::pair<float, size_t>> scored;
      for (size_t i = 0; i < pending_ids_.size(); ++i) {
        scored.emplace_back(memory::InnerProduct(q.data(), pending_.data() + i * dim, dim), i);
      }
      size_t keep = std::min(scored.size(), static_cast<size_t>(want));
      std::partial_sort(scored.begin(), scored.begin() + static_cast<long>(keep), scored.end(),
                        [](const auto& a, const auto& b) { return a.first > b.first; });
      for (size_t i = 0; i < keep; ++i) {
        consider(pending_ids_[scored[i].second], pending_.data() + scored[i].second * dim);
      }
    }
    // Every hit at this place ranks above every other (the sort at the end),
    // so of the others only the best k - (hits here) can make the answer:
    // rows are read for the place and for those alone.
    std::sort(others.begin(), others.end(), [](const auto& a, const auto& b) {
      if (a.first != b.first) return a.first > b.first;
      return a.second > b.second;
    });

    if (!recall_row_) {
      recall_row_ = std::make_unique<Stmt>(
          db_,
          "SELECT time, edge, lane, pos_m, road_type, weather, visibility_m, traffic, light, "
          "embedding, embedding_version FROM scenes WHERE id = ?");
      decision_row_ = std::make_unique<Stmt>(
          db_,
          "SELECT (SELECT r.speed_mph FROM recommendations r WHERE r.scene_id = ?1 "
          "ORDER BY r.id DESC LIMIT 1), "
          "(SELECT c.decision || '|' || IFNULL(c.final_speed_mph, '') || '|' || "
          "IFNULL(r.speed_mph, '') "
          " FROM recommendations r JOIN confirmations c ON c.recommendation_id = r.id "
          " WHERE r.scene_id = ?1 ORDER BY c.id DESC LIMIT 1)");
    }
    Stmt& row = *recall_row_;
    if (!row.ok()) return SqliteStatus(row.prepare_rc(), db_, "reading past scenes", path_);
    std::vector<long long> ids;
    for (const auto& [id, d] : place_distance) ids.push_back(id);
    size_t next_other = 0;
    for (size_t i = 0;; ++i) {
      if (i == ids.size()) {
        // The place's rows are in; then the others, best first, while the
        // answer is short (a row may have gone: read the next).
        if (next_other == others.size() || static_cast<int>(found.size()) >= k) break;
        ids.push_back(others[next_other++].second);
      }
      long long id = ids[i];
      row.Reset();
      row.Bind(1, id);
      int rc = row.Step();
      if (rc == SQLITE_DONE) continue;
      if (rc != SQLITE_ROW) return SqliteStatus(rc, db_, "reading past scenes", path_);
      MemoryHit h;
      h.scene_id = id;
      h.when = row.Text(0);
      h.edge = row.Text(1);
      h.pos_m = row.Double(3);
      h.facts = FactsFromRow(row, 4, 5, 6, 7, 8);
      std::vector<float> e = row.Floats(9);
      if (row.Int(10) != kEmbeddingVersion) e = memory::Combine(h.facts, std::nullopt);
      h.similarity = Similarity(q, e);
      h.same_place = place_distance.count(id) > 0;
      h.same_conditions = SameConditions(h.facts, now.facts);
      found[id] = std::move(h);
    }
    row.Reset();  // kept statements are reset once read, so none holds the snapshot
    std::vector<MemoryHit> hits;
    for (auto& [id, h] : found) hits.push_back(std::move(h));
    // Same place and conditions first, then same place, then likeness; the
    // newest first among equals.
    std::sort(hits.begin(), hits.end(), [](const MemoryHit& a, const MemoryHit& b) {
      int ra = (a.same_place && a.same_conditions) * 2 + a.same_place;
      int rb = (b.same_place && b.same_conditions) * 2 + b.same_place;
      if (ra != rb) return ra > rb;
      if (std::abs(a.similarity - b.similarity) > 1e-9) return a.similarity > b.similarity;
      return a.scene_id > b.scene_id;
    });
    if (static_cast<int>(hits.size()) > k) hits.resize(k);
    // What was recommended and decided, for the answer's rows only (the
    // ranking above does not depend on it; at 1M rows each costs page reads).
    Stmt& dec = *decision_row_;
    if (!dec.ok()) return SqliteStatus(dec.prepare_rc(), db_, "reading past decisions", path_);
    for (MemoryHit& h : hits) {
      dec.Reset();
      dec.Bind(1, h.scene_id);
      int rc = dec.Step();
      if (rc != SQLITE_ROW) return SqliteStatus(rc, db_, "reading past decisions", path_);
      h.recommended_speed_mph = dec.OptDouble(0);
      if (!dec.IsNull(1)) {
        // "decision|final|recommended" of the latest decision on this scene.
        std::string d = dec.Text(1);
        size_t a = d.find('|'), b = d.find('|', a + 1);
        h.decision = d.substr(0, a);
        std::string fin = d.substr(a + 1, b - a - 1), rec = d.substr(b + 1);
        if (!fin.empty()) h.confirmed_speed_mph = std::atof(fin.c_str());
        if (!rec.empty()) h.recommended_speed_mph = std::atof(rec.c_str());
      }
    }
    dec.Reset();
    return hits;
  }

  Result<std::optional<RememberedView>> RecallSameView(const Telemetry& at,
                                                       const std::string& frame) override {
    if (at.edge.empty()) return std::optional<RememberedView>{};
    const std::optional<std::vector<float>>& sig = frame_features_.Of(frame).signature;
    if (!sig) return std::optional<RememberedView>{};
    if (!same_view_) {
      same_view_ = std::make_unique<Stmt>(
          db_,
          "SELECT id, time, pos_m, road_type, weather, visibility_m, traffic, light, "
          "description, view_sig FROM scenes WHERE edge = ? AND lane = ? AND pos_bucket "
          "BETWEEN ? AND ? AND view_sig_version = ? ORDER BY id DESC LIMIT 200");
    }
    Stmt& st = *same_view_;
    if (!st.ok()) return SqliteStatus(st.prepare_rc(), db_, "looking up this place", path_);
    st.Reset();
    long long b = PosBucket(at.pos_m);
    st.Bind(1, at.edge);
    st.Bind(2, at.lane);
    st.Bind(3, b - 1);
    st.Bind(4, b + 1);
    st.Bind(5, memory::kViewSignatureVersion);
    int rc;
    while ((rc = st.Step()) == SQLITE_ROW) {
      if (std::abs(st.Double(2) - at.pos_m) > kSamePlaceRadiusM) continue;
      double d = memory::ViewDistance(*sig, st.Floats(9));
      if (d > 1) continue;
      // Newest first: the conditions the driver saw here most recently.
      RememberedView v;
      v.scene_id = st.Int(0);
      v.when = st.Text(1);
      v.facts = FactsFromRow(st, 3, 4, 5, 6, 7);
      v.description = st.Text(8);
      v.distance = d;
      st.Reset();  // ends the read: a kept statement left mid-step would hold its snapshot
      return std::optional<RememberedView>(std::move(v));
    }
    if (rc != SQLITE_DONE) return SqliteStatus(rc, db_, "looking up this place", path_);
    return std::optional<RememberedView>{};
  }

  Result<std::vector<AuditEntry>> Audit(const AuditFilter& f) override {
    std::string sql =
        "SELECT s.id, r.id, s.time, s.session, s.edge, s.lane, s.pos_m, s.road_type, s.weather, "
        "s.visibility_m, s.traffic, s.light, r.speed_mph, c.decision, c.final_speed_mph, "
        "EXISTS(SELECT 1 FROM commands m WHERE m.recommendation_id = r.id AND m.ok = 1) "
        "FROM recommendations r JOIN scenes s ON s.id = r.scene_id "
        "LEFT JOIN confirmations c ON c.id = "
        "  (SELECT MAX(c2.id) FROM confirmations c2 WHERE c2.recommendation_id = r.id) "
        "WHERE (?1 IS NULL OR s.weather = ?1) AND (?2 IS NULL OR s.road_type = ?2) "
        "AND (?3 IS NULL OR s.time >= ?3) AND (?5 IS NULL OR s.edge = ?5) ";
    if (f.decided_only) sql += "AND c.id IS NOT NULL ";
    sql += "ORDER BY r.id DESC LIMIT ?4";
    Stmt st(db_, sql.c_str());
    if (!st.ok()) return SqliteStatus(st.prepare_rc(), db_, "reading your history", path_);
    if (f.weather) st.Bind(1, std::string(ToString(*f.weather)));
    if (f.road) st.Bind(2, std::string(ToString(*f.road)));
    st.Bind(3, f.since);
    st.Bind(4, static_cast<long long>(f.limit));
    st.Bind(5, f.edge);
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
      out.push_back(std::move(e));
    }
    if (rc != SQLITE_DONE) return SqliteStatus(rc, db_, "reading your history", path_);
    return out;
  }

  Result<MemoryStats> Stats() override {
    MemoryStats s;
    const char* tables[] = {"scenes", "recommendations", "confirmations", "commands"};
    long long* counts[] = {&s.scenes, &s.recommendations, &s.confirmations, &s.commands};
    for (int i = 0; i < 4; ++i) {
      Result<long long> n = Count(std::string("SELECT count(*) FROM ") + tables[i]);
      if (!n.ok()) return n.status();
      *counts[i] = *n;
    }
    s.index_kind = index_ ? index_->kind_name() : "none";
    // Searchable rows: in faiss, or pending and scored exactly.
    s.index_rows = (index_ ? index_->size() : 0) + static_cast<long long>(pending_ids_.size());
    s.db_bytes = FileSize(path_) + FileSize(path_ + "-wal");
    s.index_bytes = FileSize(index_path_);
    s.last_rebuild = GetMeta("last_rebuild").value_or(last_rebuild_);
    s.last_rebuild_ms =
        std::atof(GetMeta("last_rebuild_ms").value_or(std::to_string(last_rebuild_ms_)).c_str());
    s.last_rebuild_reason = GetMeta("last_rebuild_reason").value_or(last_rebuild_reason_);
    s.schema_version = kSceneMemorySchemaVersion;
    s.embedding_version = kEmbeddingVersion;
    s.path = path_;
    s.index_path = index_path_;
    return s;
  }

  Status RebuildIndex() override { return Rebuild("requested"); }

  Status SaveIndex() override {
    if (options_.read_only || !index_) return Status::Ok();
    if (Status s = FlushPending(); !s.ok()) return s;
    Status s = index_->Save(index_path_, kEmbeddingVersion);
    if (s.ok()) dirty_ = false;
    return s;
  }

  // For the bench: the live index and the exact answer over the same rows.
  VectorIndex* index() { return index_.get(); }
  Status Flush() { return FlushPending(); }
  // The bench times SQLite writes and the index catching up separately.
  void DeferIndexAdds(bool defer) { defer_index_ = defer; }
  Status Exec(const char* sql, const std::string& what) {
    char* err = nullptr;
    int rc = sqlite3_exec(db_, sql, nullptr, nullptr, &err);
    sqlite3_free(err);
    return rc == SQLITE_OK ? Status::Ok() : SqliteStatus(rc, db_, what, path_);
  }

 private:
  // Vectors are added to faiss in batches (HNSW adds in parallel); a query
  // flushes first, so a scene is findable the moment RecordScene returns.
  static constexpr long long kAddBatch = 4096;

  // Confirmations and commands are the driver's word: synced to disk before
  // the call returns, whatever the default for the cheaper rows.
  // A read transaction for the length of a scope (none when one is open).
  class ReadTransaction {
   public:
    explicit ReadTransaction(sqlite3* db) : db_(db), own_(sqlite3_get_autocommit(db) != 0) {
      if (own_) own_ = sqlite3_exec(db_, "BEGIN", nullptr, nullptr, nullptr) == SQLITE_OK;
    }
    ~ReadTransaction() {
      if (own_) sqlite3_exec(db_, "COMMIT", nullptr, nullptr, nullptr);
    }
    ReadTransaction(const ReadTransaction&) = delete;
    ReadTransaction& operator=(const ReadTransaction&) = delete;

   private:
    sqlite3* db_;
    bool own_;
  };

  class FullSync {
   public:
    explicit FullSync(sqlite3* db) : db_(db) {
      sqlite3_exec(db_, "PRAGMA synchronous=FULL", nullptr, nullptr, nullptr);
    }
    ~FullSync() { sqlite3_exec(db_, "PRAGMA synchronous=NORMAL", nullptr, nullptr, nullptr); }
    FullSync(const FullSync&) = delete;
    FullSync& operator=(const FullSync&) = delete;

   private:
    sqlite3* db_;
  };

  std::string Now() const { return options_.fixed_time.empty() ? IsoNow() : options_.fixed_time; }

  Status Writable() const {
    if (options_.read_only) {
      return Status::FailedPrecondition("the memory database " + path_ + " was opened read-only");
    }
    return Status::Ok();
  }

  Result<long long> Count(const std::string& sql) {
    Stmt st(db_, sql.c_str());
    if (!st.ok()) return SqliteStatus(st.prepare_rc(), db_, "reading the memory", path_);
    int rc = st.Step();
    if (rc != SQLITE_ROW) return SqliteStatus(rc, db_, "reading the memory", path_);
    return st.Int(0);
  }

  std::optional<std::string> GetMeta(const std::string& key) {
    Stmt st(db_, "SELECT value FROM meta WHERE key = ?");
    if (!st.ok()) return std::nullopt;
    st.Bind(1, key);
    if (st.Step() != SQLITE_ROW) return std::nullopt;
    return st.Text(0);
  }

  void PutMeta(const std::string& key, const std::string& value) {
    if (options_.read_only) return;
    Stmt st(db_, "INSERT OR REPLACE INTO meta(key, value) VALUES(?, ?)");
    if (!st.ok()) return;
    st.Bind(1, key);
    st.Bind(2, value);
    st.Step();  // bookkeeping only: a failure here loses nothing that matters
  }

  Status CheckAndMigrate() {
    // A read first: a file that is not a database fails here, before any write.
    Result<long long> tables = Count("SELECT count(*) FROM sqlite_master");
    if (!tables.ok()) return tables.status();
    Result<long long> version = Count("PRAGMA user_version");
    if (!version.ok()) return version.status();
    if (*version == 0 && *tables > 0) {
      return Status::InvalidArgument(path_ +
                                     " is an SQLite database but not a scadas memory database; "
                                     "it was left untouched: pass another --memory");
    }
    if (*version > kSceneMemorySchemaVersion) {
      return Status::FailedPrecondition(path_ + " was written by a newer scadas (schema version " +
                                        std::to_string(*version) + ", this one knows " +
                                        std::to_string(kSceneMemorySchemaVersion) + ")");
    }
    if (!options_.read_only) {
      Stmt wal(db_, "PRAGMA journal_mode=WAL");
      int rc = wal.ok() ? wal.Step() : wal.prepare_rc();
      if (rc != SQLITE_ROW) return SqliteStatus(rc, db_, "switching to WAL", path_);
      // Reads through a memory map (up to SQLite's 2 GB cap) rather than a
      // pread and a copy per page: a lookup at 1M rows reads ~50 pages
      // scattered over the file, and on this VM each syscall is dear.
      if (Status s = Exec("PRAGMA synchronous=NORMAL; PRAGMA foreign_keys=ON; "
                          "PRAGMA cache_size=-16384; PRAGMA mmap_size=2147418112",
                          "configuring");
          !s.ok()) {
        return s;
      }
      if (options_.max_page_count > 0) {
        std::string sql = "PRAGMA max_page_count=" + std::to_string(options_.max_page_count);
        if (Status s = Exec(sql.c_str(), "capping the size"); !s.ok()) return s;
      }
    }
    if (*version == kSceneMemorySchemaVersion) return Status::Ok();
    if (options_.read_only) {
      return Status::FailedPrecondition(
          path_ + " needs a schema upgrade (version " + std::to_string(*version) + " to " +
          std::to_string(kSceneMemorySchemaVersion) + "), which a read-only open cannot do");
    }
    // All steps in one transaction: a failed migration leaves the old version.
    if (Status s = Exec("BEGIN IMMEDIATE", "upgrading the schema"); !s.ok()) return s;
    for (const Migration& m : kMigrations) {
      if (m.to_version <= *version) continue;
      Status s = Exec(m.sql, "upgrading the schema to version " + std::to_string(m.to_version));
      if (s.ok()) {
        std::string v = "PRAGMA user_version=" + std::to_string(m.to_version);
        s = Exec(v.c_str(), "upgrading the schema");
      }
      if (!s.ok()) {
        Exec("ROLLBACK", "rolling back");
        return s;
      }
    }
    return Exec("COMMIT", "upgrading the schema");
  }

  VectorIndex::Kind KindFor(long long rows) const {
    return rows >= options_.hnsw_threshold ? VectorIndex::Kind::kHnsw : VectorIndex::Kind::kFlat;
  }

  Status LoadOrRebuildIndex() {
    Result<long long> rows = Count("SELECT count(*) FROM scenes");
    if (!rows.ok()) return rows.status();
    Result<long long> max_id = Count("SELECT IFNULL(MAX(id), 0) FROM scenes");
    if (!max_id.ok()) return max_id.status();
    Result<long long> old = Count("SELECT count(*) FROM scenes WHERE embedding_version <> " +
                                  std::to_string(kEmbeddingVersion));
    if (!old.ok()) return old.status();
    if (*old > 0) return Rebuild("embedding version changed");
    memory::IndexMeta meta;
    Result<std::unique_ptr<VectorIndex>> loaded = VectorIndex::Load(index_path_, &meta);
    if (!loaded.ok()) {
      return Rebuild(loaded.status().code() == Status::Code::kNotFound ? "index missing"
                                                                       : "index unreadable");
    }
    if (meta.embedding_version != kEmbeddingVersion || meta.dim != EmbeddingDim()) {
      return Rebuild("embedding version changed");
    }
    if (meta.rows > *rows || meta.max_id > *max_id || (*loaded)->kind() != KindFor(meta.rows)) {
      return Rebuild("index stale");
    }
    // The index may lag behind (another process wrote, or this one was
    // killed before saving): when it holds exactly the rows up to its max id,
    // adding the newer ones catches it up; anything else is a rebuild.
    Result<long long> prefix =
        Count("SELECT count(*) FROM scenes WHERE id <= " + std::to_string(meta.max_id));
    if (!prefix.ok()) return prefix.status();
    if (*prefix != meta.rows) return Rebuild("index stale");
    index_ = std::move(*loaded);
    return CatchUp();
  }

  // Takes in rows the index has not seen (written by another process, or
  // before a crash), as pending rows.
  Status CatchUp() {
    if (!index_) return Rebuild("index missing");
    caught_up_to_ = std::max(caught_up_to_, index_->max_id());
    Stmt st(db_, "SELECT id, embedding FROM scenes WHERE id > ? ORDER BY id");
    if (!st.ok()) return SqliteStatus(st.prepare_rc(), db_, "reading scenes", path_);
    st.Bind(1, caught_up_to_);
    int rc;
    while ((rc = st.Step()) == SQLITE_ROW) {
      long long id = st.Int(0);
      caught_up_to_ = std::max(caught_up_to_, id);
      if (pending_set_.count(id)) continue;  // written by this process
      std::vector<float> e = st.Floats(1);
      if (static_cast<int>(e.size()) != EmbeddingDim()) continue;
      pending_ids_.push_back(id);
      pending_set_.insert(id);
      pending_.insert(pending_.end(), e.begin(), e.end());
    }
    if (rc != SQLITE_DONE) return SqliteStatus(rc, db_, "reading scenes", path_);
    return MaybeFlush();
  }

  // faiss's HNSW add does work in proportion to the whole index on every
  // call, so rows go in by the thousand, not one per turn.
  Status MaybeFlush() {
    long long pending = static_cast<long long>(pending_ids_.size());
    bool kind_changes = index_ && index_->kind() != KindFor(index_->size() + pending);
    if (pending < kAddBatch && !kind_changes) return Status::Ok();
    return FlushPending();
  }

  Status FlushPending() {
    if (pending_ids_.empty() || !index_) return Status::Ok();
    long long total = index_->size() + static_cast<long long>(pending_ids_.size());
    if (index_->kind() != KindFor(total)) {
      return Rebuild("grew past the HNSW threshold");
    }
    std::vector<int64_t> ids(pending_ids_.begin(), pending_ids_.end());
    Status s = index_->Add(static_cast<long long>(ids.size()), pending_.data(), ids.data());
    pending_ids_.clear();
    pending_set_.clear();
    pending_.clear();
    dirty_ = true;
    return s;
  }

  Status Rebuild(const std::string& reason) {
    auto start = std::chrono::steady_clock::now();
    pending_ids_.clear();
    pending_set_.clear();
    pending_.clear();
    Result<long long> rows = Count("SELECT count(*) FROM scenes");
    if (!rows.ok()) return rows.status();
    auto index = std::make_unique<VectorIndex>(EmbeddingDim(), KindFor(*rows));
    Stmt st(db_,
            "SELECT id, embedding, embedding_version, road_type, weather, visibility_m, traffic, "
            "light, "
            "image_desc, image_desc_version FROM scenes ORDER BY id");
    if (!st.ok()) return SqliteStatus(st.prepare_rc(), db_, "rebuilding the index", path_);
    std::vector<int64_t> ids;
    std::vector<float> vecs;
    std::vector<std::pair<long long, std::vector<float>>> reembedded;
    ids.reserve(static_cast<size_t>(*rows));
    vecs.reserve(static_cast<size_t>(*rows) * EmbeddingDim());
    int rc;
    while ((rc = st.Step()) == SQLITE_ROW) {
      std::vector<float> e = st.Floats(1);
      if (st.Int(2) != kEmbeddingVersion || static_cast<int>(e.size()) != EmbeddingDim()) {
        std::optional<std::vector<float>> desc;
        if (st.Int(9) == kImageDescriptorVersion) desc = st.Floats(8);
        e = memory::Combine(FactsFromRow(st, 3, 4, 5, 6, 7), desc);
        reembedded.emplace_back(st.Int(0), e);
      }
      ids.push_back(st.Int(0));
      vecs.insert(vecs.end(), e.begin(), e.end());
    }
    if (rc != SQLITE_DONE) return SqliteStatus(rc, db_, "rebuilding the index", path_);
    if (Status s = index->Add(static_cast<long long>(ids.size()), vecs.data(), ids.data()); !s.ok())
      return s;
    if (!reembedded.empty() && !options_.read_only) {
      // The new embeddings go back to the truth, in one transaction.
      if (Status s = Exec("BEGIN IMMEDIATE", "storing new embeddings"); !s.ok()) return s;
      Stmt up(db_, "UPDATE scenes SET embedding = ?, embedding_version = ? WHERE id = ?");
      for (const auto& [id, e] : reembedded) {
        up.Reset();
        up.BindBlob(1, e.data(), static_cast<int>(e.size() * sizeof(float)));
        up.Bind(2, kEmbeddingVersion);
        up.Bind(3, id);
        if (int urc = up.Step(); urc != SQLITE_DONE) {
          Exec("ROLLBACK", "rolling back");
          return SqliteStatus(urc, db_, "storing new embeddings", path_);
        }
      }
      if (Status s = Exec("COMMIT", "storing new embeddings"); !s.ok()) return s;
    }
    index_ = std::move(index);
    dirty_ = true;
    last_rebuild_ms_ =
        std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
    last_rebuild_ = IsoNow();
    last_rebuild_reason_ = reason;
    PutMeta("last_rebuild", last_rebuild_);
    PutMeta("last_rebuild_ms", std::to_string(last_rebuild_ms_));
    PutMeta("last_rebuild_reason", reason);
    return SaveIndex();
  }

  SceneMemoryOptions options_;
  std::string path_;
  std::string index_path_;
  sqlite3* db_;
  std::unique_ptr<VectorIndex> index_;
  memory::FrameFeatures frame_features_;  // this turn's frame, described once
  // Prepared once: RecallSameView and Recall run every recommendation turn.
  std::unique_ptr<Stmt> anchor_;
  std::unique_ptr<Stmt> same_view_;
  std::unique_ptr<Stmt> recall_row_;
  std::unique_ptr<Stmt> decision_row_;
  std::vector<long long> pending_ids_;  // rows in SQLite, not yet in faiss
  std::unordered_set<long long> pending_set_;
  long long caught_up_to_ = 0;  // every row up to this id is in faiss or pending
  std::vector<float> pending_;
  bool dirty_ = false;
  bool defer_index_ = false;
  std::string last_rebuild_;
  double last_rebuild_ms_ = 0;
  std::string last_rebuild_reason_;
};

// A turn decodes a camera frame (700 kB at 640x360) to describe it. Left to
// glibc, a buffer that size is mapped from the kernel and handed back on
// every call (or the heap top trimmed), and on this VM those page faults cost
// more than the decoding: 2 ms instead of 0.5 (README: memory bench). Kept in
// the heap, it is reused. Process-wide, set once by the first Open().
void KeepFrameBuffersInTheHeap() {
  static const bool once = [] {
    mallopt(M_MMAP_THRESHOLD, 64 << 20);
    mallopt(M_TRIM_THRESHOLD, 256 << 20);
    return true;
  }();
  (void)once;
}

Result<std::unique_ptr<SqliteSceneMemory>> OpenImpl(const SceneMemoryOptions& options,
                                                    const std::string& path) {
  if (path.empty()) return Status::InvalidArgument("no memory database path given");
  KeepFrameBuffersInTheHeap();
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

// Bench data: scenes from a few dozen "places" (looks), each seen under
// random conditions, with sensor-like noise on the image descriptor.
struct BenchGen {
  explicit BenchGen(unsigned seed) : state(seed) {}
  unsigned long long state;
  double Uniform() {
    state = state * 6364136223846793005ULL + 1442695040888963407ULL;
    return static_cast<double>((state >> 11) & ((1ULL << 53) - 1)) /
           static_cast<double>(1ULL << 53);
  }
  double Gauss() {
    double u = std::max(1e-12, Uniform()), v = Uniform();
    return std::sqrt(-2 * std::log(u)) * std::cos(2 * std::numbers::pi * v);
  }
};

// Camera-like frames for the bench: sky, road, lane marks, sensor noise;
// 640x360 JPEG at the renderer's quality (85).
std::vector<std::string> BenchFrames(int n) {
  std::vector<std::string> out;
  cv::RNG rng(7);
  for (int i = 0; i < n; ++i) {
    cv::Mat img(360, 640, CV_8UC3);
    for (int y = 0; y < img.rows; ++y) {
      const bool sky = y < 150 + 10 * i;
      img.row(y).setTo(sky ? cv::Scalar(200 - y / 2, 170 - y / 3, 140 + 10 * i)
                           : cv::Scalar(70 + i * 5, 75, 80));
    }
    std::vector<cv::Point> road = {{250, 160 + 10 * i}, {390, 160 + 10 * i}, {640, 360}, {0, 360}};
    cv::fillConvexPoly(img, road, cv::Scalar(60, 60, 60));
    cv::line(img, {320, 170 + 10 * i}, {320, 360}, cv::Scalar(230, 230, 230), 4);
    cv::Mat noise(img.size(), CV_8UC3);
    rng.fill(noise, cv::RNG::NORMAL, 0, 8);
    img += noise;
    std::vector<unsigned char> buf;
    cv::imencode(".jpg", img, buf, {cv::IMWRITE_JPEG_QUALITY, 85});
    out.emplace_back(buf.begin(), buf.end());
  }
  return out;
}

}  // namespace

Result<std::unique_ptr<SceneMemory>> SceneMemory::Open(const SceneMemoryOptions& options,
                                                       const std::string& path) {
  Result<std::unique_ptr<SqliteSceneMemory>> m = OpenImpl(options, path);
  if (!m.ok()) return m.status();
  return std::unique_ptr<SceneMemory>(std::move(*m));
}

namespace {
// VmRSS, or another "Name:" line of /proc/self/status, in MB.
double StatusMb(const char* name) {
  FILE* f = std::fopen("/proc/self/status", "r");
  if (f == nullptr) return 0;
  char line[256];
  const size_t n = std::strlen(name);
  double kb = 0;
  while (std::fgets(line, sizeof line, f) != nullptr) {
    if (std::strncmp(line, name, n) == 0 && line[n] == ':') {
      kb = std::atof(line + n + 1);
      break;
    }
  }
  std::fclose(f);
  return kb / 1024;
}
}  // namespace

Result<MemoryBenchResult> RunMemoryBench(const MemoryBenchOptions& o) {
  namespace fs = std::filesystem;
  if (o.rows <= 0 || o.queries <= 0)
    return Status::InvalidArgument("bench needs --rows and --queries above 0");
  std::error_code ec;
  fs::path dir = o.dir.empty()
                     ? fs::temp_directory_path() / ("scadas-bench-" + std::to_string(getpid()))
                     : fs::path(o.dir);
  fs::create_directories(dir, ec);
  if (ec) return Status::IOError("cannot create " + dir.string() + ": " + ec.message());
  std::string path = (dir / "bench.db").string();
  for (const char* suffix : {"", "-wal", "-shm", ".faiss", ".faiss.json"})
    fs::remove(path + suffix, ec);

  MemoryBenchResult r;
  {
    SceneMemoryOptions opts;
    Result<std::unique_ptr<SqliteSceneMemory>> opened = OpenImpl(opts, path);
    if (!opened.ok()) return opened.status();
    SqliteSceneMemory& m = **opened;
    BenchGen g(42);
    // 4096 places, each seen under random conditions. Road scenes vary
    // along few factors (light, sky, road width, curvature, clutter, ...), so
    // a place's descriptor is a smooth function of 6 latent factors, with
    // per-visit jitter and sensor noise on top.
    constexpr int kPlaces = 4096, kLatent = 6;
    const int image_dim = memory::ImageDescriptorDim();
    std::vector<std::vector<double>> mix(image_dim, std::vector<double>(kLatent));
    for (auto& row : mix) {
      for (double& x : row) x = g.Gauss();
    }
    std::vector<std::vector<double>> places(kPlaces, std::vector<double>(kLatent));
    for (auto& p : places) {
      for (double& x : p) x = 2 * g.Uniform() - 1;
    }
    auto make = [&](SceneObservation* obs, std::vector<float>* desc) {
      int place = static_cast<int>(g.Uniform() * kPlaces);
      obs->telemetry.edge = "e" + std::to_string(place);
      obs->telemetry.pos_m = g.Uniform() * 500;
      obs->facts.road_type = g.Uniform() < 0.5 ? RoadType::kHighway : RoadType::kUrban;
      obs->facts.weather = static_cast<Weather>(1 + static_cast<int>(g.Uniform() * 3));
      obs->facts.light = g.Uniform() < 0.7 ? Light::kDay : Light::kNight;
      obs->facts.traffic = static_cast<Traffic>(1 + static_cast<int>(g.Uniform() * 3));
      obs->facts.visibility_m = 30 + g.Uniform() * 1500;
      double z[kLatent];
      for (int k = 0; k < kLatent; ++k) z[k] = places[place][k] + 0.05 * g.Gauss();
      desc->resize(image_dim);
      for (int i = 0; i < image_dim; ++i) {
        double v = 0;
        for (int k = 0; k < kLatent; ++k) v += mix[i][k] * z[k];
        (*desc)[i] = static_cast<float>(std::tanh(v) + 0.05 * g.Gauss());
      }
    };
    SceneObservation obs;
    std::vector<float> desc;
    // Rows go in as the agent writes them (a scene and its recommendation,
    // and for every third a decision; one transaction each) up to 20k; past
    // that, in transactions of 10k (a fleet import) so a 1M run finishes on a
    // small machine. The index catches up afterwards, in one batch
    // (index_build_s), as it would on the next Open() or Recall().
    auto tell = [&](const std::string& phase, long long done, long long total) {
      if (o.progress) o.progress(phase, done, total);
    };
    m.DeferIndexAdds(true);
    auto t0 = std::chrono::steady_clock::now();
    const long long batch = o.rows > 20'000 ? 10'000 : 1;
    const long long rows_step = std::max(1LL, o.rows / 100);
    for (long long i = 0; i < o.rows; ++i) {
      if (i % rows_step == 0) tell("inserting rows", i, o.rows);
      if (batch > 1 && i % batch == 0) {
        if (Status s = m.Exec("BEGIN", "bench"); !s.ok()) return s;
      }
      make(&obs, &desc);
      Result<long long> id = m.InsertScene(obs, desc);
      if (!id.ok()) return id.status();
      const double speed = 25 + 5 * static_cast<int>(g.Uniform() * 9);
      Result<long long> rec = m.RecordRecommendation(*id, std::nullopt, speed, "");
      if (!rec.ok()) return rec.status();
      if (i % 3 == 0) {
        const bool modified = g.Uniform() < 0.3;
        Status s =
            m.RecordDecision(*rec, modified ? DriverDecision::kModified : DriverDecision::kAccepted,
                             modified ? speed - 5 : speed);
        if (!s.ok()) return s;
      }
      if (batch > 1 && (i % batch == batch - 1 || i == o.rows - 1)) {
        if (Status s = m.Exec("COMMIT", "bench"); !s.ok()) return s;
      }
    }
    tell("inserting rows", o.rows, o.rows);
    auto t1 = std::chrono::steady_clock::now();
    tell("building the index", 0, 0);
    // Rows past the HNSW threshold make Flush rebuild the index as HNSW.
    m.DeferIndexAdds(false);
    if (Status s = m.Flush(); !s.ok()) return s;
    auto t2 = std::chrono::steady_clock::now();
    r.rows = o.rows;
    r.insert_per_s = o.rows / std::chrono::duration<double>(t1 - t0).count();
    r.index_build_s = std::chrono::duration<double>(t2 - t1).count();
    r.index = m.index()->kind_name();

    // A query is Recall() in a recommendation turn: anchor lookup, index
    // search, the answer's rows and decisions, for a turn whose camera frame
    // is described (a 640x360 JPEG, as the renderer sends). The turn
    // describes its frame once, in its first memory call, for all of them
    // (memory/frame_features.hpp): that is timed on its own (frame_ms) and
    // with the query (turn_p99_ms). The descriptor searched with is the
    // synthetic one, so queries look like the rows. One query in four is at
    // a place never seen (no anchor rows: the answer comes from the index).
    std::vector<std::string> frames = BenchFrames(8);
    std::vector<double> ms, cpu_ms, frame_ms, turn_ms;
    std::vector<std::vector<float>> recall_queries;
    auto cpu_now = [] {
      timespec c{};
      clock_gettime(CLOCK_THREAD_CPUTIME_ID, &c);
      return c.tv_sec * 1e3 + c.tv_nsec / 1e6;
    };
    const int query_step = std::max(1, o.queries / 20);
    for (int qi = 0; qi < o.queries; ++qi) {
      if (qi % query_step == 0) tell("querying", qi, o.queries);
      make(&obs, &desc);
      if (qi % 4 == 3) obs.telemetry.edge = "unseen" + std::to_string(qi);
      if (qi < 200) recall_queries.push_back(memory::Combine(obs.facts, desc));
      const std::string& frame = frames[static_cast<size_t>(qi) % frames.size()];
      // A turn's lookup comes after other work (the model, the camera), not
      // right after the last lookup: queries are 10 ms apart, so each meets
      // the caches as a turn does (back to back they are ~0.3 ms faster).
      std::this_thread::sleep_for(std::chrono::milliseconds(10));
      auto f0 = std::chrono::steady_clock::now();
      memory::FrameFeatureSet seen = memory::DescribeFrame(frame);
      auto q0 = std::chrono::steady_clock::now();
      const double c0 = cpu_now();
      Result<std::vector<MemoryHit>> hits = m.RecallDescribed(obs, desc, 10);
      const double c1 = cpu_now();
      auto q1 = std::chrono::steady_clock::now();
      if (!seen.descriptor || !seen.signature) {
        return Status::Internal("the bench frame did not decode");
      }
      if (!hits.ok()) return hits.status();
      ms.push_back(std::chrono::duration<double, std::milli>(q1 - q0).count());
      frame_ms.push_back(std::chrono::duration<double, std::milli>(q0 - f0).count());
      turn_ms.push_back(std::chrono::duration<double, std::milli>(q1 - f0).count());
      cpu_ms.push_back(c1 - c0);
    }
    r.rss_mb = StatusMb("VmRSS");  // before the exact index below doubles the vectors
    r.rss_file_mb = StatusMb("RssFile");

    tell("querying", o.queries, o.queries);
    tell("checking recall", 0, 0);
    // The exact answer: a flat index over the same rows.
    VectorIndex exact(EmbeddingDim(), VectorIndex::Kind::kFlat);
    {
      sqlite3* db = nullptr;
      sqlite3_open_v2(path.c_str(), &db, SQLITE_OPEN_READONLY, nullptr);
      {
        Stmt all(db, "SELECT id, embedding FROM scenes ORDER BY id");
        std::vector<int64_t> ids;
        std::vector<float> vecs;
        while (all.Step() == SQLITE_ROW) {
          ids.push_back(all.Int(0));
          std::vector<float> e = all.Floats(1);
          vecs.insert(vecs.end(), e.begin(), e.end());
        }
        if (Status s = exact.Add(static_cast<long long>(ids.size()), vecs.data(), ids.data());
            !s.ok()) {
          sqlite3_close(db);
          return s;
        }
      }
      sqlite3_close(db);
    }
    double recall_sum = 0;
    for (const std::vector<float>& qv : recall_queries) {
      std::vector<int64_t> a, b;
      std::vector<float> sa, sb;
      if (Status s = m.index()->Search(qv.data(), 10, &a, &sa); !s.ok()) return s;
      if (Status s = exact.Search(qv.data(), 10, &b, &sb); !s.ok()) return s;
      int common = 0;
      for (int64_t id : a) common += std::count(b.begin(), b.end(), id) > 0;
      recall_sum += b.empty() ? 1.0 : static_cast<double>(common) / static_cast<double>(b.size());
    }
    r.recall_at_10 = recall_sum / std::max<size_t>(1, recall_queries.size());
    auto pct = [](std::vector<double> v, double p) {
      std::sort(v.begin(), v.end());
      return v[std::min(v.size() - 1, static_cast<size_t>(std::ceil(v.size() * p)) - 1)];
    };
    r.p50_ms = pct(ms, 0.5);
    r.p99_ms = pct(ms, 0.99);
    r.p99_cpu_ms = pct(cpu_ms, 0.99);
    r.frame_ms = pct(frame_ms, 0.5);
    r.turn_p99_ms = pct(turn_ms, 0.99);
  }
  if (o.keep) return r;
  for (const char* suffix : {"", "-wal", "-shm", ".faiss", ".faiss.json"}) {
    fs::remove(path + suffix, ec);
  }
  if (o.dir.empty()) fs::remove(dir, ec);
  return r;
}

}  // namespace scadas
