#include "index_sync.hpp"

#include <algorithm>
#include <chrono>
#include <optional>

#include "embedding.hpp"
#include "schema.hpp"
#include "sqlite_db.hpp"

namespace scadas::memory {
namespace {

// Rows go into faiss in batches of this many (HNSW adds in parallel).
constexpr long long kAddBatch = 4096;

}  // namespace

IndexSync::IndexSync(sqlite3* db, std::string db_path, std::string index_path, bool read_only,
                     long long hnsw_threshold)
    : db_(db),
      db_path_(std::move(db_path)),
      index_path_(std::move(index_path)),
      read_only_(read_only),
      hnsw_threshold_(hnsw_threshold) {}

VectorIndex::Kind IndexSync::KindFor(long long rows) const {
  return rows >= hnsw_threshold_ ? VectorIndex::Kind::kHnsw : VectorIndex::Kind::kFlat;
}

Result<long long> IndexSync::Count(const std::string& sql) const {
  return QueryInt(db_, sql, "reading the memory", db_path_);
}

long long IndexSync::rows() const {
  return (index_ ? index_->size() : 0) + static_cast<long long>(pending_ids_.size());
}

Status IndexSync::LoadOrRebuild() {
  Result<long long> rows = Count("SELECT count(*) FROM scenes");
  if (!rows.ok()) return rows.status();
  Result<long long> max_id = Count("SELECT IFNULL(MAX(id), 0) FROM scenes");
  if (!max_id.ok()) return max_id.status();
  Result<long long> old = Count("SELECT count(*) FROM scenes WHERE embedding_version <> " +
                                std::to_string(kEmbeddingVersion));
  if (!old.ok()) return old.status();
  if (*old > 0) return Rebuild("embedding version changed");
  IndexMeta meta;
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

Status IndexSync::CatchUp() {
  if (!index_) return Rebuild("index missing");
  caught_up_to_ = std::max(caught_up_to_, index_->max_id());
  Stmt st(db_, "SELECT id, embedding FROM scenes WHERE id > ? ORDER BY id");
  if (!st.ok()) return SqliteStatus(st.prepare_rc(), db_, "reading scenes", db_path_);
  st.Bind(1, caught_up_to_);
  int rc;
  while ((rc = st.Step()) == SQLITE_ROW) {
    long long id = st.Int(0);
    caught_up_to_ = std::max(caught_up_to_, id);
    if (pending_set_.count(id)) continue;  // written by this process
    std::vector<float> e = st.Floats(1);
    if (static_cast<int>(e.size()) != EmbeddingDim()) continue;
    AddPending(id, e);
  }
  if (rc != SQLITE_DONE) return SqliteStatus(rc, db_, "reading scenes", db_path_);
  return MaybeFlush();
}

Status IndexSync::Add(long long id, const std::vector<float>& embedding) {
  AddPending(id, embedding);
  return defer_adds_ ? Status::Ok() : MaybeFlush();
}

void IndexSync::AddPending(long long id, const std::vector<float>& embedding) {
  pending_ids_.push_back(id);
  pending_set_.insert(id);
  pending_.insert(pending_.end(), embedding.begin(), embedding.end());
}

void IndexSync::ClearPending() {
  pending_ids_.clear();
  pending_set_.clear();
  pending_.clear();
}

Status IndexSync::Nearest(const std::vector<float>& query, int want,
                          std::vector<std::pair<double, long long>>* out) const {
  // Each scored from its vector in memory, not from a row read back.
  const size_t dim = static_cast<size_t>(EmbeddingDim());
  if (index_) {
    std::vector<int64_t> nn;
    std::vector<float> scores, vectors;
    if (Status s = index_->Search(query.data(), want, &nn, &scores, &vectors); !s.ok()) return s;
    for (size_t i = 0; i < nn.size(); ++i) {
      out->emplace_back(SimilarityOf(query.data(), vectors.data() + i * dim), nn[i]);
    }
  }
  if (!pending_ids_.empty()) {
    std::vector<std::pair<float, size_t>> scored;
    for (size_t i = 0; i < pending_ids_.size(); ++i) {
      scored.emplace_back(InnerProduct(query.data(), pending_.data() + i * dim, dim), i);
    }
    size_t keep = std::min(scored.size(), static_cast<size_t>(want));
    std::partial_sort(scored.begin(), scored.begin() + static_cast<long>(keep), scored.end(),
                      [](const auto& a, const auto& b) { return a.first > b.first; });
    for (size_t i = 0; i < keep; ++i) {
      const float* v = pending_.data() + scored[i].second * dim;
      out->emplace_back(SimilarityOf(query.data(), v), pending_ids_[scored[i].second]);
    }
  }
  return Status::Ok();
}

Status IndexSync::MaybeFlush() {
  long long pending = static_cast<long long>(pending_ids_.size());
  bool kind_changes = index_ && index_->kind() != KindFor(index_->size() + pending);
  if (pending < kAddBatch && !kind_changes) return Status::Ok();
  return Flush();
}

Status IndexSync::Flush() {
  if (pending_ids_.empty() || !index_) return Status::Ok();
  long long total = index_->size() + static_cast<long long>(pending_ids_.size());
  if (index_->kind() != KindFor(total)) return Rebuild("grew past the HNSW threshold");
  std::vector<int64_t> ids(pending_ids_.begin(), pending_ids_.end());
  Status s = index_->Add(static_cast<long long>(ids.size()), pending_.data(), ids.data());
  ClearPending();
  dirty_ = true;
  return s;
}

Status IndexSync::Rebuild(const std::string& reason) {
  auto start = std::chrono::steady_clock::now();
  ClearPending();
  Result<long long> rows = Count("SELECT count(*) FROM scenes");
  if (!rows.ok()) return rows.status();
  auto index = std::make_unique<VectorIndex>(EmbeddingDim(), KindFor(*rows));
  Stmt st(db_,
          "SELECT id, embedding, embedding_version, road_type, weather, visibility_m, traffic, "
          "light, image_desc, image_desc_version FROM scenes ORDER BY id");
  if (!st.ok()) return SqliteStatus(st.prepare_rc(), db_, "rebuilding the index", db_path_);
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
      e = Combine(FactsFromRow(st, 3, 4, 5, 6, 7), desc);
      reembedded.emplace_back(st.Int(0), e);
    }
    ids.push_back(st.Int(0));
    vecs.insert(vecs.end(), e.begin(), e.end());
  }
  if (rc != SQLITE_DONE) return SqliteStatus(rc, db_, "rebuilding the index", db_path_);
  if (Status s = index->Add(static_cast<long long>(ids.size()), vecs.data(), ids.data()); !s.ok())
    return s;
  if (!reembedded.empty() && !read_only_) {
    // The new embeddings go back to the truth, in one transaction.
    if (Status s = Exec(db_, "BEGIN IMMEDIATE", "storing new embeddings", db_path_); !s.ok())
      return s;
    Stmt up(db_, "UPDATE scenes SET embedding = ?, embedding_version = ? WHERE id = ?");
    for (const auto& [id, e] : reembedded) {
      up.Reset();
      up.BindBlob(1, e.data(), static_cast<int>(e.size() * sizeof(float)));
      up.Bind(2, kEmbeddingVersion);
      up.Bind(3, id);
      if (int urc = up.Step(); urc != SQLITE_DONE) {
        Exec(db_, "ROLLBACK", "rolling back", db_path_);
        return SqliteStatus(urc, db_, "storing new embeddings", db_path_);
      }
    }
    if (Status s = Exec(db_, "COMMIT", "storing new embeddings", db_path_); !s.ok()) return s;
  }
  index_ = std::move(index);
  dirty_ = true;
  last_rebuild_.ms =
      std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
  last_rebuild_.when = IsoNow();
  last_rebuild_.reason = reason;
  if (!read_only_) {
    PutMeta(db_, "last_rebuild", last_rebuild_.when);
    PutMeta(db_, "last_rebuild_ms", std::to_string(last_rebuild_.ms));
    PutMeta(db_, "last_rebuild_reason", reason);
  }
  return Save();
}

Status IndexSync::Save() {
  if (read_only_ || !index_) return Status::Ok();
  if (Status s = Flush(); !s.ok()) return s;
  Status s = index_->Save(index_path_, kEmbeddingVersion);
  if (s.ok()) dirty_ = false;
  return s;
}

void IndexSync::SaveOnClose() {
  // A few pending rows are not worth rewriting a big HNSW index for: the
  // next Open() catches them up from SQLite. A flat index is cheap to save.
  bool small = index_ && index_->kind() == VectorIndex::Kind::kFlat;
  if (dirty_ || (small && !pending_ids_.empty())) Save();
}

}  // namespace scadas::memory
