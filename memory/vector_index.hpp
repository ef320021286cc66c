// The faiss side of the scene memory, private to memory/: an inner-product
// index keyed by scene id, exact (flat) or approximate (HNSW), and its file.
#pragma once

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "scadas/status.hpp"

namespace faiss {
struct Index;
}

namespace scadas::memory {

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
  // Best k by inner product; ids of -1 (not enough rows) are dropped.
  Status Search(const float* query, int k, std::vector<int64_t>* ids,
                std::vector<float>* scores) const;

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
};

}  // namespace scadas::memory
