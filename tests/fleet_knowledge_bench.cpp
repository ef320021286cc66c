// fleet_knowledge_bench: what one car's memory costs when it holds the
// fleet's knowledge of its routes (issue 18): the file's growth and the
// lookup a recommendation turn makes (SceneMemory::FleetSummaryAt).
//   build/tests/fleet_knowledge_bench [--edges N] [--buckets N] [--lookups N]
// A route of N edges, each with M 50 m buckets, every bucket known in all six
// conditions (clear / rain / fog x day / night): the most the fleet can send.
// Not a test: figures, no pass/fail (docs/fleet.md quotes them).
#include <algorithm>
#include <chrono>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <iostream>
#include <nlohmann/json.hpp>
#include <vector>

#include "scadas/memory/memory_outbox.hpp"
#include "scadas/memory/scene_memory.hpp"
#include "test_fixtures.hpp"

namespace scadas {
namespace {

long long FileBytes(const std::string& db) {
  std::error_code ec;
  long long n = 0;
  for (const char* suffix : {"", "-wal"}) {
    auto size = std::filesystem::file_size(db + suffix, ec);
    if (!ec) n += static_cast<long long>(size);
  }
  return n;
}

int Run(int edges, int buckets, int lookups) {
  testing::TempDir dir;
  const std::string db = dir.file("car.db");
  Result<std::unique_ptr<SceneMemory>> memory = SceneMemory::Open({}, db);
  if (!memory.ok()) {
    std::cerr << memory.status().ToString() << "\n";
    return 1;
  }
  const long long empty_bytes = FileBytes(db);
  std::vector<std::string> route;
  std::vector<FleetPlaceSummary> known;
  for (int e = 0; e < edges; ++e) {
    route.push_back("edge" + std::to_string(e));
    for (int b = 0; b < buckets; ++b) {
      for (Weather w : {Weather::kClear, Weather::kRain, Weather::kFog}) {
        for (Light l : {Light::kDay, Light::kNight}) {
          FleetPlaceSummary f;
          f.edge = route.back();
          f.pos_bucket = b;
          f.weather = w;
          f.light = l;
          f.drivers = 5 + (e + b) % 40;
          f.median_mph = 30 + (b % 5) * 5;
          f.p25_mph = f.median_mph - 5;
          f.p75_mph = f.median_mph + 5;
          f.updated = "2026-12-15T12:00:00Z";
          known.push_back(f);
        }
      }
    }
  }
  Result<std::unique_ptr<MemoryOutbox>> outbox = MemoryOutbox::Open(db);
  if (!outbox.ok()) return 1;
  auto t0 = std::chrono::steady_clock::now();
  if (!(*outbox)->StoreFleetSummaries(route, known).ok()) return 1;
  const double store_ms =
      std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
  std::vector<double> ms;
  for (int i = 0; i < lookups; ++i) {
    Telemetry at;
    at.edge = route[static_cast<size_t>(i % edges)];
    at.pos_m = (i * 37 % (buckets * 50));
    SceneFacts facts;
    facts.weather = i % 3 == 0 ? Weather::kFog : Weather::kRain;
    facts.light = i % 2 == 0 ? Light::kDay : Light::kNight;
    auto s = std::chrono::steady_clock::now();
    Result<std::optional<FleetPlaceSummary>> hit = (*memory)->FleetSummaryAt(at, facts);
    ms.push_back(
        std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - s).count());
    if (!hit.ok() || !*hit) return 1;
  }
  std::sort(ms.begin(), ms.end());
  auto at = [&](double q) {
    return ms[std::min(ms.size() - 1, static_cast<size_t>(q * ms.size()))];
  };
  const long long full_bytes = FileBytes(db);
  nlohmann::json j = {
      {"edges", edges},
      {"buckets_per_edge", buckets},
      {"summaries", known.size()},
      {"store_ms", store_ms},
      {"db_bytes_before", empty_bytes},
      {"db_bytes_after", full_bytes},
      {"bytes_per_summary", static_cast<double>(full_bytes - empty_bytes) / known.size()},
      {"lookup_p50_ms", at(0.5)},
      {"lookup_p99_ms", at(0.99)}};
  std::cout << j.dump() << "\n";
  return 0;
}

}  // namespace
}  // namespace scadas

int main(int argc, char** argv) {
  int edges = 64, buckets = 40, lookups = 10'000;
  for (int i = 1; i + 1 < argc; i += 2) {
    if (std::strcmp(argv[i], "--edges") == 0) edges = std::atoi(argv[i + 1]);
    if (std::strcmp(argv[i], "--buckets") == 0) buckets = std::atoi(argv[i + 1]);
    if (std::strcmp(argv[i], "--lookups") == 0) lookups = std::atoi(argv[i + 1]);
  }
  if (edges < 1 || buckets < 1 || lookups < 1) {
    std::cerr << "usage: fleet_knowledge_bench [--edges N] [--buckets N] [--lookups N]\n";
    return 2;
  }
  return scadas::Run(edges, buckets, lookups);
}
