#include "vector_index.hpp"

#include <faiss/IndexFlat.h>
#include <faiss/IndexHNSW.h>
#include <faiss/IndexIDMap.h>
#include <faiss/impl/AuxIndexStructures.h>
#include <faiss/impl/DistanceComputer.h>
#include <faiss/impl/FaissException.h>
#include <faiss/index_io.h>
#include <faiss/utils/Heap.h>
#include <omp.h>

#include <algorithm>
#include <climits>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <optional>
#include <stdexcept>
#include <system_error>

namespace scadas::memory {

// Debian's faiss 1.7.3 is built for baseline x86-64 and computes distances
// with its scalar reference loop (fvec_inner_product_ref); this one is
// compiled for AVX-512, AVX2 and the baseline, the best picked at load time.
__attribute__((target_clones("avx512f", "avx2", "default"))) float InnerProduct(const float* a,
                                                                                const float* b,
                                                                                size_t dim) {
  float s = 0;
#pragma omp simd reduction(+ : s)
  for (size_t i = 0; i < dim; ++i) s += a[i] * b[i];
  return s;
}

namespace {

// HNSW: 16 links a node, efConstruction 40 (faiss's default), efSearch 64.
// On the bench's scenes (README table) that keeps recall@10 at 0.99 at 1M
// rows with the search itself near 0.1 ms; a query asks for 40 hits, so
// efSearch below 40 changes nothing, and 96 buys 0.005 of recall for 50 %
// more time.
constexpr int kHnswM = 16;
constexpr int kHnswEfConstruction = 40;
constexpr int kHnswEfSearch = 64;
constexpr int kMaxAddThreads = 2;

faiss::Index* MakeInner(int dim, VectorIndex::Kind kind) {
  if (kind == VectorIndex::Kind::kFlat) return new faiss::IndexFlatIP(dim);
  auto* h = new faiss::IndexHNSWFlat(dim, kHnswM, faiss::METRIC_INNER_PRODUCT);
  h->hnsw.efConstruction = kHnswEfConstruction;
  h->hnsw.efSearch = kHnswEfSearch;
  return h;
}

// HNSW minimises a distance: the negated inner product, computed with
// InnerProduct below rather than faiss's scalar loop.
class NegativeInnerProduct final : public faiss::DistanceComputer {
 public:
  NegativeInnerProduct(const float* xb, size_t dim) : xb_(xb), dim_(dim) {}
  void set_query(const float* x) override { q_ = x; }
  float operator()(idx_t i) override {
    return -InnerProduct(q_, xb_ + static_cast<size_t>(i) * dim_, dim_);
  }
  float symmetric_dis(idx_t i, idx_t j) override {
    return -InnerProduct(xb_ + static_cast<size_t>(i) * dim_, xb_ + static_cast<size_t>(j) * dim_,
                         dim_);
  }

 private:
  const float* xb_;
  size_t dim_;
  const float* q_ = nullptr;
};

// FNV-1a over the file, 8 bytes a step: a torn or scribbled index is caught
// before faiss parses it (faiss trusts the sizes it reads).
std::optional<std::string> FileChecksum(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return std::nullopt;
  uint64_t h = 1469598103934665603ULL;
  std::vector<char> buf(1 << 20);
  while (in) {
    in.read(buf.data(), static_cast<std::streamsize>(buf.size()));
    std::streamsize n = in.gcount();
    std::streamsize i = 0;
    for (; i + 8 <= n; i += 8) {
      uint64_t w;
      std::memcpy(&w, buf.data() + i, 8);
      h = (h ^ w) * 1099511628211ULL;
    }
    for (; i < n; ++i) h = (h ^ static_cast<unsigned char>(buf[i])) * 1099511628211ULL;
  }
  char out[17];
  std::snprintf(out, sizeof out, "%016llx", static_cast<unsigned long long>(h));
  return std::string(out);
}

}  // namespace

VectorIndex::VectorIndex(int dim, Kind kind) : dim_(dim), kind_(kind) {
  auto* map = new faiss::IndexIDMap(MakeInner(dim, kind));
  map->own_fields = true;
  index_.reset(map);
}

VectorIndex::VectorIndex(int dim, Kind kind, faiss::Index* index)
    : dim_(dim), kind_(kind), index_(index) {}

VectorIndex::~VectorIndex() = default;

long long VectorIndex::size() const { return index_->ntotal; }

Status VectorIndex::Add(long long n, const float* vectors, const int64_t* ids) {
  if (n <= 0) return Status::Ok();
  // At most 2 threads: this runs on small, shared machines, where more
  // OpenMP threads than cores spin and slow everyone down.
  const int threads = omp_get_max_threads();
  omp_set_num_threads(std::min(threads, kMaxAddThreads));
  try {
    index_->add_with_ids(n, vectors, ids);
  } catch (const std::exception& e) {
    omp_set_num_threads(threads);
    return Status::Internal(std::string("faiss add failed: ") + e.what());
  }
  omp_set_num_threads(threads);
  for (long long i = 0; i < n; ++i) max_id_ = std::max<long long>(max_id_, ids[i]);
  return Status::Ok();
}

Status VectorIndex::Search(const float* query, int k, std::vector<int64_t>* ids,
                           std::vector<float>* scores, std::vector<float>* vectors) const {
  ids->clear();
  scores->clear();
  if (vectors != nullptr) vectors->clear();
  const long long n = index_->ntotal;
  if (k <= 0 || n == 0) return Status::Ok();
  // The whole query runs here, on this thread: faiss's own search opens an
  // OpenMP region even for one query, and on a busy 2-core machine its
  // threads' spin-waits cost milliseconds.
  auto* map = static_cast<faiss::IndexIDMap*>(index_.get());
  std::vector<faiss::Index::idx_t> pos(static_cast<size_t>(k));
  std::vector<float> score(static_cast<size_t>(k));
  const float* xb = nullptr;
  if (kind_ == Kind::kHnsw) {
    auto* h = dynamic_cast<faiss::IndexHNSWFlat*>(map->index);
    auto* storage = h != nullptr ? dynamic_cast<const faiss::IndexFlat*>(h->storage) : nullptr;
    if (storage == nullptr) return Status::Internal("the HNSW index has no flat storage");
    xb = storage->get_xb();
    if (!visited_ || visited_->visited.size() != static_cast<size_t>(n)) {
      visited_ = std::make_unique<faiss::VisitedTable>(static_cast<int>(n));
    }
    NegativeInnerProduct dis(xb, static_cast<size_t>(dim_));
    dis.set_query(query);
    faiss::maxheap_heapify(static_cast<size_t>(k), score.data(), pos.data());
    try {
      h->hnsw.search(dis, k, pos.data(), score.data(), *visited_);
    } catch (const std::exception& e) {
      visited_.reset();
      return Status::Internal(std::string("faiss search failed: ") + e.what());
    }
    faiss::maxheap_reorder(static_cast<size_t>(k), score.data(), pos.data());
    visited_->advance();
    for (float& s : score) s = -s;
  } else {
    // Exact: one pass over the rows, best k in a heap.
    xb = static_cast<const faiss::IndexFlat*>(map->index)->get_xb();
    faiss::minheap_heapify(static_cast<size_t>(k), score.data(), pos.data());
    const size_t d = static_cast<size_t>(dim_);
    for (long long i = 0; i < n; ++i) {
      float s = InnerProduct(query, xb + static_cast<size_t>(i) * d, d);
      if (s > score[0])
        faiss::minheap_replace_top(static_cast<size_t>(k), score.data(), pos.data(), s, i);
    }
    faiss::minheap_reorder(static_cast<size_t>(k), score.data(), pos.data());
  }
  for (int i = 0; i < k; ++i) {
    if (pos[i] < 0 || pos[i] >= n) continue;
    ids->push_back(map->id_map[static_cast<size_t>(pos[i])]);
    scores->push_back(score[i]);
    if (vectors != nullptr) {
      const float* v = xb + static_cast<size_t>(pos[i]) * static_cast<size_t>(dim_);
      vectors->insert(vectors->end(), v, v + dim_);
    }
  }
  return Status::Ok();
}

Status VectorIndex::Save(const std::string& path, int embedding_version) const {
  std::string tmp = path + ".tmp";
  std::string meta_tmp = path + ".json.tmp";
  try {
    faiss::write_index(index_.get(), tmp.c_str());
  } catch (const std::exception& e) {
    std::error_code ec;
    std::filesystem::remove(tmp, ec);
    return Status::IOError("could not write the index " + path + ": " + e.what());
  }
  std::optional<std::string> checksum = FileChecksum(tmp);
  if (!checksum) return Status::IOError("could not read back the index " + tmp);
  nlohmann::json meta = {{"rows", size()},    {"checksum", *checksum},
                         {"max_id", max_id_}, {"embedding_version", embedding_version},
                         {"dim", dim_},       {"kind", kind_name()}};
  {
    std::ofstream out(meta_tmp, std::ios::trunc);
    out << meta.dump() << "\n";
    out.flush();
    if (!out) {
      std::error_code ec;
      std::filesystem::remove(tmp, ec);
      std::filesystem::remove(meta_tmp, ec);
      return Status::IOError("could not write " + meta_tmp + " (disk full?)");
    }
  }
  std::error_code ec;
  std::filesystem::rename(tmp, path, ec);
  if (!ec) std::filesystem::rename(meta_tmp, path + ".json", ec);
  if (ec) return Status::IOError("could not replace the index " + path + ": " + ec.message());
  return Status::Ok();
}

Result<std::unique_ptr<VectorIndex>> VectorIndex::Load(const std::string& path, IndexMeta* meta) {
  std::error_code ec;
  if (!std::filesystem::exists(path, ec) || !std::filesystem::exists(path + ".json", ec)) {
    return Status::NotFound("no index file at " + path);
  }
  try {
    std::ifstream in(path + ".json");
    nlohmann::json j = nlohmann::json::parse(in);
    // A corrupted file's 1e300 must not reach an int conversion (undefined):
    // a count that is not a whole number makes the file unreadable.
    auto whole = [&j](const char* key) {
      const nlohmann::json& v = j.at(key);
      if (!v.is_number_integer())
        throw std::invalid_argument(std::string("'") + key + "' is not a whole number");
      return v.get<long long>();
    };
    meta->rows = whole("rows");
    meta->max_id = whole("max_id");
    meta->embedding_version =
        static_cast<int>(std::clamp<long long>(whole("embedding_version"), -1, INT_MAX));
    meta->dim = static_cast<int>(std::clamp<long long>(whole("dim"), -1, INT_MAX));
    meta->kind = j.at("kind").get<std::string>();
    if (FileChecksum(path) != j.at("checksum").get<std::string>()) {
      return Status::InvalidArgument("index " + path + " does not match its checksum");
    }
  } catch (const std::exception& e) {
    return Status::InvalidArgument("unreadable index metadata " + path + ".json: " + e.what());
  }
  std::unique_ptr<faiss::Index> index;
  try {
    index.reset(faiss::read_index(path.c_str()));
  } catch (const std::exception& e) {
    return Status::InvalidArgument("unreadable index " + path + ": " + e.what());
  }
  auto* map = dynamic_cast<faiss::IndexIDMap*>(index.get());
  if (map == nullptr || index->d != meta->dim || index->ntotal != meta->rows) {
    return Status::InvalidArgument("index " + path + " does not match its metadata");
  }
  Kind kind = Kind::kFlat;
  if (auto* h = dynamic_cast<faiss::IndexHNSWFlat*>(map->index)) {
    kind = Kind::kHnsw;
    h->hnsw.efSearch = kHnswEfSearch;
  } else if (dynamic_cast<faiss::IndexFlatIP*>(map->index) == nullptr) {
    return Status::InvalidArgument("index " + path + " is of an unexpected kind");
  }
  if (meta->kind != (kind == Kind::kFlat ? "flat" : "hnsw")) {
    return Status::InvalidArgument("index " + path + " does not match its metadata");
  }
  const int dim = static_cast<int>(index->d);
  std::unique_ptr<VectorIndex> out(new VectorIndex(dim, kind, index.release()));
  out->max_id_ = meta->max_id;
  return out;
}

}  // namespace scadas::memory
