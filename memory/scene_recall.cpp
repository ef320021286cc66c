// Reading the memory for a turn: past scenes like this one (Recall) and the
// scene whose frame showed what this frame shows (RecallSameView). The SQL
// reads are here; the order of the answer is ranking.cpp's.
#include <algorithm>
#include <cmath>

#include "embedding.hpp"
#include "schema.hpp"
#include "sqlite_scene_memory.hpp"
#include "view_signature.hpp"

namespace scadas::memory {

namespace {

// One driver's scenes near a position on an edge; the index (driver, edge,
// pos_bucket, pos_m) answers it without reading rows.
constexpr const char* kSamePlaceSql =
    "SELECT id, pos_m FROM scenes WHERE driver = ? AND edge = ? AND pos_bucket BETWEEN ? AND ? "
    "ORDER BY id DESC LIMIT 200";

// One driver's scenes near a position in a lane whose view signature is of
// this version, newest first.
constexpr const char* kSameViewSql =
    "SELECT id, time, pos_m, road_type, weather, visibility_m, traffic, light, "
    "description, view_sig FROM scenes WHERE driver = ? AND edge = ? AND lane = ? AND "
    "pos_bucket BETWEEN ? AND ? AND view_sig_version = ? ORDER BY id DESC LIMIT 200";

// One scene, as Recall ranks it, if it is the driver's (the index holds
// every driver's scenes).
constexpr const char* kSceneRowSql =
    "SELECT time, edge, lane, pos_m, road_type, weather, visibility_m, traffic, light, "
    "embedding, embedding_version FROM scenes WHERE id = ? AND driver = ?";

constexpr const char* kFleetSummarySql =
    "SELECT drivers, median_mph, p25_mph, p75_mph, updated FROM fleet_summaries "
    "WHERE edge = ? AND pos_bucket = ? AND weather = ? AND light = ?";

// A scene's latest recommendation, and its latest decision with the
// recommendation that decision was on (NULLs when there is none).
constexpr const char* kDecisionSql =
    "SELECT (SELECT speed_mph FROM recommendations WHERE scene_id = ?1 "
    "        ORDER BY id DESC LIMIT 1), "
    "  c.decision, c.final_speed_mph, r.speed_mph "
    "FROM (SELECT 1) "
    "LEFT JOIN confirmations c ON c.id = "
    "  (SELECT MAX(c2.id) FROM recommendations r2 "
    "   JOIN confirmations c2 ON c2.recommendation_id = r2.id WHERE r2.scene_id = ?1) "
    "LEFT JOIN recommendations r ON r.id = c.recommendation_id";

}  // namespace

Result<std::vector<MemoryHit>> SqliteSceneMemory::Recall(const SceneObservation& now, int k) {
  if (!now.frame) return RecallDescribed(now, std::nullopt, k);
  return RecallDescribed(now, frame_features_.Of(*now.frame).descriptor, k);
}

Result<std::vector<MemoryHit>> SqliteSceneMemory::RecallDescribed(
    const SceneObservation& now, const std::optional<std::vector<float>>& desc, int k) {
  if (k <= 0) return std::vector<MemoryHit>{};
  ReadTransaction txn(db_);  // one snapshot and one lock for all the reads below
  if (Status s = index_.CatchUp(); !s.ok()) return s;
  RecallQuery query{Combine(now.facts, desc), now.facts};
  // The map anchor first: the same place is a lookup, not a guess.
  Result<std::map<long long, double>> place = SamePlace(now.telemetry);
  if (!place.ok()) return place.status();
  // Then likeness: the index's best and the rows not in faiss yet. The
  // index holds every driver's scenes and ReadCandidates keeps this
  // driver's, so while the answer is short and the index has more, ask it
  // for more.
  Result<std::vector<RecallCandidate>> rows = std::vector<RecallCandidate>{};
  for (int want = std::max(k * 4, 40);; want *= 4) {
    std::vector<std::pair<double, long long>> others;  // (similarity, id), not at this place
    if (Status s = index_.Nearest(query.embedding, want, &others); !s.ok()) return s;
    const size_t found = others.size();
    std::erase_if(others, [&](const auto& o) { return place->count(o.second) > 0; });
    SortByLikeness(&others);
    rows = ReadCandidates(*place, others, k);
    if (!rows.ok()) return rows.status();
    if (static_cast<int>(rows->size()) >= k || static_cast<long long>(found) >= index_.rows() ||
        static_cast<long long>(found) < want)
      break;
  }
  std::vector<MemoryHit> hits = RankRecall(query, std::move(*rows), k);
  if (Status s = ReadDecisions(&hits); !s.ok()) return s;
  return hits;
}

Result<std::map<long long, double>> SqliteSceneMemory::SamePlace(const Telemetry& at) {
  std::map<long long, double> place;
  if (at.edge.empty()) return place;
  if (Status s = PrepareOnce(db_, &anchor_, kSamePlaceSql, "looking up this place", path_); !s.ok())
    return s;
  Stmt& st = *anchor_;
  st.Reset();
  long long b = PosBucket(at.pos_m);
  st.Bind(1, options_.driver);
  st.Bind(2, at.edge);
  st.Bind(3, b - 1);
  st.Bind(4, b + 1);
  int rc;
  while ((rc = st.Step()) == SQLITE_ROW) {
    double d = std::abs(st.Double(1) - at.pos_m);
    if (d <= kSamePlaceRadiusM) place[st.Int(0)] = d;
  }
  if (rc != SQLITE_DONE) return SqliteStatus(rc, db_, "looking up this place", path_);
  return place;
}

Result<std::vector<RecallCandidate>> SqliteSceneMemory::ReadCandidates(
    const std::map<long long, double>& place,
    const std::vector<std::pair<double, long long>>& others, int k) {
  if (Status s = PrepareOnce(db_, &recall_row_, kSceneRowSql, "reading past scenes", path_);
      !s.ok())
    return s;
  Stmt& row = *recall_row_;
  // Every hit at this place ranks above every other, so of the others only
  // the best k - (hits here) can make the answer: rows are read for the
  // place and for those alone.
  std::vector<long long> ids;
  for (const auto& [id, d] : place) ids.push_back(id);
  std::vector<RecallCandidate> out;
  size_t next_other = 0;
  for (size_t i = 0;; ++i) {
    if (i == ids.size()) {
      // The place's rows are in; then the others, best first, while the
      // answer is short (a row may have gone: read the next).
      if (next_other == others.size() || static_cast<int>(out.size()) >= k) break;
      ids.push_back(others[next_other++].second);
    }
    long long id = ids[i];
    row.Reset();
    row.Bind(1, id);
    row.Bind(2, options_.driver);
    int rc = row.Step();
    if (rc == SQLITE_DONE) continue;  // gone, or another driver's
    if (rc != SQLITE_ROW) return SqliteStatus(rc, db_, "reading past scenes", path_);
    RecallCandidate c;
    c.hit.scene_id = id;
    c.hit.when = row.Text(0);
    c.hit.edge = row.Text(1);
    c.hit.pos_m = row.Double(3);
    c.hit.facts = FactsFromRow(row, 4, 5, 6, 7, 8);
    c.embedding =
        row.Int(10) == kEmbeddingVersion ? row.Floats(9) : Combine(c.hit.facts, std::nullopt);
    c.same_place = place.count(id) > 0;
    out.push_back(std::move(c));
  }
  row.Reset();  // kept statements are reset once read, so none holds the snapshot
  return out;
}

Status SqliteSceneMemory::ReadDecisions(std::vector<MemoryHit>* hits) {
  // For the answer's rows only (the ranking does not depend on it; at 1M
  // rows each costs page reads).
  if (Status s = PrepareOnce(db_, &decision_row_, kDecisionSql, "reading past decisions", path_);
      !s.ok())
    return s;
  Stmt& dec = *decision_row_;
  for (MemoryHit& h : *hits) {
    dec.Reset();
    dec.Bind(1, h.scene_id);
    int rc = dec.Step();
    if (rc != SQLITE_ROW) return SqliteStatus(rc, db_, "reading past decisions", path_);
    h.recommended_speed_mph = dec.OptDouble(0);
    if (!dec.IsNull(1)) {
      h.decision = dec.Text(1);
      h.confirmed_speed_mph = dec.OptDouble(2);
      // What the decision was on, when that recommendation named a value.
      if (!dec.IsNull(3)) h.recommended_speed_mph = dec.Double(3);
    }
  }
  dec.Reset();
  return Status::Ok();
}

Result<std::optional<RememberedView>> SqliteSceneMemory::RecallSameView(const Telemetry& at,
                                                                        const std::string& frame) {
  if (at.edge.empty()) return std::optional<RememberedView>{};
  const std::optional<std::vector<float>>& sig = frame_features_.Of(frame).signature;
  if (!sig) return std::optional<RememberedView>{};
  if (Status s = PrepareOnce(db_, &same_view_, kSameViewSql, "looking up this place", path_);
      !s.ok())
    return s;
  Stmt& st = *same_view_;
  st.Reset();
  long long b = PosBucket(at.pos_m);
  st.Bind(1, options_.driver);
  st.Bind(2, at.edge);
  st.Bind(3, at.lane);
  st.Bind(4, b - 1);
  st.Bind(5, b + 1);
  st.Bind(6, kViewSignatureVersion);
  int rc;
  while ((rc = st.Step()) == SQLITE_ROW) {
    if (std::abs(st.Double(2) - at.pos_m) > kSamePlaceRadiusM) continue;
    double d = ViewDistance(*sig, st.Floats(9));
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

Result<std::optional<FleetPlaceSummary>> SqliteSceneMemory::FleetSummaryAt(
    const Telemetry& at, const SceneFacts& facts) {
  Stmt st(db_, kFleetSummarySql);
  if (!st.ok()) return SqliteStatus(st.prepare_rc(), db_, "reading the fleet's summary", path_);
  FleetPlaceSummary f;
  f.edge = at.edge;
  f.pos_bucket = PosBucket(at.pos_m);
  f.weather = facts.weather;
  f.light = facts.light;
  st.Bind(1, f.edge);
  st.Bind(2, f.pos_bucket);
  st.Bind(3, std::string(ToString(f.weather)));
  st.Bind(4, std::string(ToString(f.light)));
  int rc = st.Step();
  if (rc == SQLITE_DONE) return std::optional<FleetPlaceSummary>{};
  if (rc != SQLITE_ROW) return SqliteStatus(rc, db_, "reading the fleet's summary", path_);
  f.drivers = static_cast<int>(st.Int(0));
  f.median_mph = st.Double(1);
  f.p25_mph = st.Double(2);
  f.p75_mph = st.Double(3);
  f.updated = st.Text(4);
  return std::optional<FleetPlaceSummary>(std::move(f));
}

}  // namespace scadas::memory
