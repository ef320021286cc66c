// The faiss side of the scene memory, private to memory/: an inner-product
// index keyed by scene id, exact (flat) or approximate (HNSW), and its file.
#pragma once

#include <cstddef>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "scadas/core/status.hpp"

namespace faiss {
struct Index;
struct VisitedTable;
}  // namespace faiss

namespace scadas::memory {

// a . b over dim floats, vectorised for the machine it runs on.
float InnerProduct(const float* a, const float* b, size_t dim);

// What the saved index claims to hold; Open() compares it with SQLite.
struct IndexMeta {
  long long rows = 0;
  long long max_id = 0;
  int embedding_version = 0;
  int dim = 0;
  std::string kind;  // "flat" or "hnsw"
};

class VectorIndex {
 public:
  enum class Kind { kFlat, kHnsw };
  VectorIndex(int dim, Kind kind);
  ~VectorIndex();
  VectorIndex(const VectorIndex&) = delete;
  VectorIndex& operator=(const VectorIndex&) = delete;

  Kind kind() const { return kind_; }
  std::string kind_name() const { return kind_ == Kind::kFlat ? "flat" : "hnsw"; }
  int dim() const { return dim_; }
  long long size() const;
  long long max_id() const { return max_id_; }

  // n vectors of dim() floats, row-major, with their scene ids.
  Status Add(long long n, const float* vectors, const int64_t* ids);
  // Best k by inner product, best first; ids of -1 (not enough rows) are
  // dropped. With `vectors`, also the stored vectors of the hits (row-major,
  // dim() floats each), so a caller can score them without reading SQLite.
  // Runs on the calling thread alone (no OpenMP), without allocating per row:
  // not thread-safe, like the SceneMemory that owns it.
  Status Search(const float* query, int k, std::vector<int64_t>* ids, std::vector<float>* scores,
                std::vector<float>* vectors = nullptr) const;

  // Writes the index and a meta sidecar ("<path>.json") atomically (temp +
  // rename), so a crash leaves either the old pair or the new one.
  Status Save(const std::string& path, int embedding_version) const;
  // Reads both; kNotFound when absent, kInvalidArgument when unreadable.
  static Result<std::unique_ptr<VectorIndex>> Load(const std::string& path, IndexMeta* meta);

 private:
  VectorIndex(int dim, Kind kind, faiss::Index* index);
  int dim_;
  Kind kind_;
  std::unique_ptr<faiss::Index> index_;
  long long max_id_ = 0;
  // HNSW's visited flags, one byte a row, kept between queries (faiss's own
  // search allocates and clears them on every call: 1 MB at 1M rows).
  mutable std::unique_ptr<faiss::VisitedTable> visited_;
};

}  // namespace scadas::memory
