// Keeps the faiss index of the scene embeddings in step with the scenes
// table, private to memory/. SQLite is the truth; the index is a cache, saved
// beside the database, that is loaded when it matches SQLite, caught up when
// it only lags behind (rows another process wrote, or written before a
// crash), and rebuilt from SQLite otherwise.
//
// Rows not in faiss yet are "pending": held in memory and scored exactly by
// Nearest(), so a scene is findable the moment it is stored, while faiss
// takes them in by the thousand (HNSW's add does work in proportion to the
// whole index on every call).
#pragma once

#include <sqlite3.h>

#include <memory>
#include <string>
#include <unordered_set>
#include <utility>
#include <vector>

#include "scadas/core/status.hpp"
#include "vector_index.hpp"

namespace scadas::memory {

// When the index was last rebuilt, how long it took and why.
struct RebuildRecord {
  std::string when;  // ISO-8601 UTC, "" if never
  double ms = 0;
  std::string reason;
};

class IndexSync {
 public:
  // `db` stays owned by the caller and open while this lives. Read-only: the
  // index is built in memory only and nothing is written.
  IndexSync(sqlite3* db, std::string db_path, std::string index_path, bool read_only,
            long long hnsw_threshold);
  IndexSync(const IndexSync&) = delete;
  IndexSync& operator=(const IndexSync&) = delete;

  // On Open(): loads the saved index, catching it up or rebuilding it as the
  // scenes table demands (re-embedding rows of an older embedding version).
  Status LoadOrRebuild();
  // Takes in rows of the scenes table the index has not seen.
  Status CatchUp();
  // Scene `id`, just stored by this process with `embedding`.
  Status Add(long long id, const std::vector<float>& embedding);
  // Up to `want` of the index's best for `query` and as many of the pending
  // rows', as (similarity, scene id), unordered.
  Status Nearest(const std::vector<float>& query, int want,
                 std::vector<std::pair<double, long long>>* out) const;

  Status Rebuild(const std::string& reason);
  // Moves the pending rows into faiss and writes the index file.
  Status Save();
  // On close: saves when it is worth it (see the .cpp).
  void SaveOnClose();

  // Searchable rows: in faiss, or pending.
  long long rows() const;
  std::string kind_name() const { return index_ ? index_->kind_name() : "none"; }
  const RebuildRecord& last_rebuild() const { return last_rebuild_; }

  // For the bench, which times SQLite writes and the index catching up
  // separately: with adds deferred, rows stay pending until Flush().
  void DeferAdds(bool defer) { defer_adds_ = defer; }
  Status Flush();
  const VectorIndex* index() const { return index_.get(); }

 private:
  VectorIndex::Kind KindFor(long long rows) const;
  Result<long long> Count(const std::string& sql) const;
  void AddPending(long long id, const std::vector<float>& embedding);
  void ClearPending();
  Status MaybeFlush();

  sqlite3* db_;
  std::string db_path_;
  std::string index_path_;
  bool read_only_;
  long long hnsw_threshold_;
  std::unique_ptr<VectorIndex> index_;
  std::vector<long long> pending_ids_;  // rows in SQLite, not yet in faiss
  std::unordered_set<long long> pending_set_;
  std::vector<float> pending_;  // their embeddings, row-major
  long long caught_up_to_ = 0;  // every row up to this id is in faiss or pending
  bool dirty_ = false;          // faiss holds rows the saved file does not
  bool defer_adds_ = false;
  RebuildRecord last_rebuild_;
};

}  // namespace scadas::memory
