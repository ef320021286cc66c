// `scadas memory bench`: a fresh database filled with synthetic scenes the
// way the agent writes them, then timed queries against it.
#include <sqlite3.h>
#include <time.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <numbers>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <system_error>
#include <thread>

#include "embedding.hpp"
#include "frame_features.hpp"
#include "scadas/memory/scene_memory.hpp"
#include "sqlite_db.hpp"
#include "sqlite_scene_memory.hpp"
#include "vector_index.hpp"

namespace scadas {
namespace {

using memory::Combine;
using memory::DescribeFrame;
using memory::FrameFeatureSet;
using memory::ImageDescriptorDim;
using memory::OpenSqliteSceneMemory;
using memory::SqliteSceneMemory;
using memory::Stmt;
using memory::VectorIndex;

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
    Result<std::unique_ptr<SqliteSceneMemory>> opened = OpenSqliteSceneMemory(opts, path);
    if (!opened.ok()) return opened.status();
    SqliteSceneMemory& m = **opened;
    BenchGen g(42);
    // 4096 places, each seen under random conditions. Road scenes vary
    // along few factors (light, sky, road width, curvature, clutter, ...), so
    // a place's descriptor is a smooth function of 6 latent factors, with
    // per-visit jitter and sensor noise on top.
    constexpr int kPlaces = 4096, kLatent = 6;
    const int image_dim = ImageDescriptorDim();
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
    m.index_sync().DeferAdds(true);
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
    m.index_sync().DeferAdds(false);
    if (Status s = m.index_sync().Flush(); !s.ok()) return s;
    auto t2 = std::chrono::steady_clock::now();
    r.rows = o.rows;
    r.insert_per_s = o.rows / std::chrono::duration<double>(t1 - t0).count();
    r.index_build_s = std::chrono::duration<double>(t2 - t1).count();
    r.index = m.index_sync().index()->kind_name();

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
      if (qi < 200) recall_queries.push_back(Combine(obs.facts, desc));
      const std::string& frame = frames[static_cast<size_t>(qi) % frames.size()];
      // A turn's lookup comes after other work (the model, the camera), not
      // right after the last lookup: queries are 10 ms apart, so each meets
      // the caches as a turn does (back to back they are ~0.3 ms faster).
      std::this_thread::sleep_for(std::chrono::milliseconds(10));
      auto f0 = std::chrono::steady_clock::now();
      FrameFeatureSet seen = DescribeFrame(frame);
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
      if (Status s = m.index_sync().index()->Search(qv.data(), 10, &a, &sa); !s.ok()) return s;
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
