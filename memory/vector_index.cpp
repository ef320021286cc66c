#include "vector_index.hpp"

#include <faiss/IndexFlat.h>
#include <faiss/IndexHNSW.h>
#include <faiss/IndexIDMap.h>
#include <faiss/impl/FaissException.h>
#include <faiss/index_io.h>
#include <malloc.h>
#include <omp.h>

#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <optional>
#include <nlohmann/json.hpp>
#include <system_error>

namespace scadas::memory {
namespace {

// HNSW: 16 links a node, efConstruction 40 (faiss's default), efSearch 64.
// On the bench's scenes (README table) that keeps recall@10 near 1 with
// queries under a millisecond of CPU; M 32 / efSearch 128 cost twice the
// time for no measurable recall.
constexpr int kHnswM = 16;
constexpr int kHnswEfConstruction = 40;
constexpr int kHnswEfSearch = 64;
constexpr int kMaxAddThreads = 2;

// faiss's HNSW search allocates a visited table of one byte per row on
// every query (1 MB at 1M rows). Left to glibc, that memory is mmapped and
// unmapped each time, and the page faults cost milliseconds on a VM; kept in
// the heap, a query pays a memset. Process-wide, set once.
void KeepQueryBuffersInTheHeap() {
  static const bool once = [] {
    mallopt(M_MMAP_THRESHOLD, 64 << 20);
    mallopt(M_TRIM_THRESHOLD, 256 << 20);
    return true;
  }();
  (void)once;
}

faiss::Index* MakeInner(int dim, VectorIndex::Kind kind) {
  if (kind == VectorIndex::Kind::kFlat) return new faiss::IndexFlatIP(dim);
  KeepQueryBuffersInTheHeap();
  auto* h = new faiss::IndexHNSWFlat(dim, kHnswM, faiss::METRIC_INNER_PRODUCT);
  h->hnsw.efConstruction = kHnswEfConstruction;
  h->hnsw.efSearch = kHnswEfSearch;
  return h;
}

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
                           std::vector<float>* scores) const {
  ids->clear();
  scores->clear();
  if (k <= 0 || index_->ntotal == 0) return Status::Ok();
  std::vector<faiss::Index::idx_t> labels(k);
  std::vector<float> dist(k);
  // One query gains nothing from OpenMP, and on a busy machine its threads'
  // spin-waits cost milliseconds: search on this thread alone.
  const int threads = omp_get_max_threads();
  omp_set_num_threads(1);
  try {
    index_->search(1, query, k, dist.data(), labels.data());
  } catch (const std::exception& e) {
    omp_set_num_threads(threads);
    return Status::Internal(std::string("faiss search failed: ") + e.what());
  }
  omp_set_num_threads(threads);
  for (int i = 0; i < k; ++i) {
    if (labels[i] < 0) continue;
    ids->push_back(labels[i]);
    scores->push_back(dist[i]);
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
  nlohmann::json meta = {{"rows", size()},
                         {"checksum", *checksum},
                         {"max_id", max_id_},
                         {"embedding_version", embedding_version},
                         {"dim", dim_},
                         {"kind", kind_name()}};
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
    meta->rows = j.at("rows").get<long long>();
    meta->max_id = j.at("max_id").get<long long>();
    meta->embedding_version = j.at("embedding_version").get<int>();
    meta->dim = j.at("dim").get<int>();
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
    KeepQueryBuffersInTheHeap();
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
