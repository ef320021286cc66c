// SceneMemory on SQLite (the truth) and faiss (a cache of the embeddings),
// private to memory/. One job a file:
//   scene_memory_open.cpp  Open(): the path checks, the file, the schema, the index
//   schema.cpp             the tables and their migrations
//   scene_store.cpp        storing scenes, recommendations, decisions, commands; audit; stats
//   scene_recall.cpp       Recall() and RecallSameView(): the reads
//   ranking.cpp            how Recall orders what it found (pure)
//   index_sync.cpp         keeping the faiss index in step with SQLite
//   memory_bench.cpp       RunMemoryBench (`scadas memory bench`)
#pragma once

#include <sqlite3.h>

#include <map>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "frame_features.hpp"
#include "index_sync.hpp"
#include "ranking.hpp"
#include "scadas/memory/scene_memory.hpp"
#include "sqlite_db.hpp"

namespace scadas::memory {

class SqliteSceneMemory final : public SceneMemory {
 public:
  // Takes ownership of `db`, an open connection to `path`.
  SqliteSceneMemory(SceneMemoryOptions options, std::string path, sqlite3* db);
  ~SqliteSceneMemory() override;

  // Checks and migrates the schema, then loads or rebuilds the index.
  Status Init();

  Result<long long> RecordScene(const SceneObservation& scene) override;
  Result<long long> RecordRecommendation(long long scene_id, std::optional<FunctionCall> proposal,
                                         std::optional<double> speed_mph,
                                         const std::string& reason) override;
  Status RecordDecision(long long recommendation_id, DriverDecision decision,
                        std::optional<double> final_mph) override;
  Status RecordCommand(std::optional<long long> recommendation_id,
                       const CommandResult& command) override;
  Result<std::vector<MemoryHit>> Recall(const SceneObservation& now, int k) override;
  Result<std::optional<RememberedView>> RecallSameView(const Telemetry& at,
                                                       const std::string& frame) override;
  Result<std::vector<AuditEntry>> Audit(const AuditFilter& filter) override;
  Result<std::optional<FleetPlaceSummary>> FleetSummaryAt(const Telemetry& at,
                                                          const SceneFacts& facts) override;
  Result<MemoryStats> Stats() override;
  Status RebuildIndex() override { return index_.Rebuild("requested"); }
  Status SaveIndex() override { return index_.Save(); }

  // The part of RecordScene after the frame is described (the bench feeds
  // synthetic descriptors here).
  Result<long long> InsertScene(const SceneObservation& scene,
                                const std::optional<std::vector<float>>& desc,
                                const std::optional<std::vector<float>>& sig = std::nullopt);
  // The part of Recall after the frame is described (the bench feeds
  // synthetic descriptors here, after describing a real frame for its cost).
  Result<std::vector<MemoryHit>> RecallDescribed(const SceneObservation& now,
                                                 const std::optional<std::vector<float>>& desc,
                                                 int k);

  // For the bench: the index, and transactions around its inserts.
  IndexSync& index_sync() { return index_; }
  Status Exec(const char* sql, const std::string& what) {
    return memory::Exec(db_, sql, what, path_);
  }

 private:
  // The time rows are stamped with (options_.fixed_time in tests).
  std::string Now() const;
  Status Writable() const;
  // The vehicle rows are stamped with: options_.vehicle, else the database's.
  const std::string& Vehicle() const { return vehicle_; }
  // Appends the outbox row of `kind`'s row `id` (inside the caller's
  // transaction, so the row and its outbox entry are stored together).
  Status AppendOutbox(OutboxKind kind, long long id, const std::string& what);
  // Scenes at `at`'s place: id -> distance along the edge (m).
  Result<std::map<long long, double>> SamePlace(const Telemetry& at);
  // The rows Recall ranks: every scene at this place, then `others` in
  // order while fewer than k rows are read.
  Result<std::vector<RecallCandidate>> ReadCandidates(
      const std::map<long long, double>& place,
      const std::vector<std::pair<double, long long>>& others, int k);
  // What was recommended and decided at each hit's scene.
  Status ReadDecisions(std::vector<MemoryHit>* hits);

  SceneMemoryOptions options_;
  std::string path_;
  std::string index_path_;
  sqlite3* db_;
  std::string vehicle_;  // set by Init()
  IndexSync index_;
  FrameFeatures frame_features_;  // this turn's frame, described once
  // Prepared once: RecallSameView and Recall run every recommendation turn.
  std::unique_ptr<Stmt> anchor_;
  std::unique_ptr<Stmt> same_view_;
  std::unique_ptr<Stmt> recall_row_;
  std::unique_ptr<Stmt> decision_row_;
  std::unique_ptr<Stmt> outbox_[4];  // AppendOutbox's, by OutboxKind
};

// SceneMemory::Open, with the concrete type (the bench drives its seams).
Result<std::unique_ptr<SqliteSceneMemory>> OpenSqliteSceneMemory(const SceneMemoryOptions& options,
                                                                 const std::string& path);

}  // namespace scadas::memory
