// scadas memory audit|stats|rebuild-index|bench, and opening the memory for
// the other subcommands (--memory PATH, --no-memory).
#include <chrono>
#include <cstdio>
#include <ctime>
#include <iostream>
#include <memory>
#include <nlohmann/json.hpp>

#include "cli_common.hpp"
#include "scadas/core/road_conditions.hpp"
#include "scadas/memory/audit_query.hpp"
#include "scadas/memory/scene_memory.hpp"

namespace scadas::cli {

Result<std::unique_ptr<SceneMemory>> OpenMemory(const GlobalOptions& g, bool* used_default,
                                                const std::string& session) {
  if (used_default != nullptr) *used_default = g.memory_path.empty();
  return SceneMemory::Open(g.MemoryOptions(session), g.MemoryPath());
}

Result<std::unique_ptr<SceneMemory>> OpenMemoryForAgent(const GlobalOptions& g,
                                                        const std::string& session) {
  if (g.no_memory) return std::unique_ptr<SceneMemory>();
  bool used_default = false;
  std::time_t now = std::time(nullptr);
  std::tm tm{};
  gmtime_r(&now, &tm);
  char stamp[32];
  std::strftime(stamp, sizeof stamp, "%Y-%m-%dT%H:%M:%SZ", &tm);
  Result<std::unique_ptr<SceneMemory>> m = OpenMemory(g, &used_default, session + " " + stamp);
  if (!m.ok() && used_default) {
    // The default file is a convenience: without it the agent still drives.
    std::cerr << "scadas: warning: scene memory off: " << m.status().message() << "\n";
    return std::unique_ptr<SceneMemory>();
  }
  return m;
}

namespace {

struct AuditOptions {
  std::string weather, road, since;
  int limit = kDefaultAuditLimit;
};

struct BenchOptions {
  long long rows = 10'000;
  int queries = 1000;
  std::string dir;
  bool keep = false;
};

std::string Fmt(std::optional<double> v) {
  if (!v) return "-";
  char b[32];
  std::snprintf(b, sizeof b, "%.0f", *v);
  return b;
}

int RunAudit(const GlobalOptions& g, const AuditOptions& o) {
  AuditQueryText q;
  if (!o.weather.empty()) q.weather = o.weather;
  if (!o.road.empty()) q.road = o.road;
  if (!o.since.empty()) q.since = o.since;
  q.limit = std::to_string(o.limit);
  Result<AuditFilter> f = ParseAuditQuery(q, "--");
  if (!f.ok()) return Fail(f.status().message());
  Result<std::unique_ptr<SceneMemory>> m = OpenMemory(g, nullptr);
  if (!m.ok()) return Fail(m.status().message());
  Result<std::vector<AuditEntry>> rows = (*m)->Audit(*f);
  if (!rows.ok()) return Fail(rows.status().message());
  if (!g.json) {
    std::printf("%-24s %-12s %-10s %-5s %-7s %-6s %6s  %4s %-9s %5s %s\n", "when", "driver", "edge",
                "lane", "pos_m", "weather", "vis_m", "rec", "decision", "final", "applied");
  }
  for (const AuditEntry& e : *rows) {
    if (g.json) {
      std::cout << nlohmann::json(e).dump() << "\n";
    } else {
      std::printf("%-24s %-12s %-10s %-5d %-7.0f %-6s %6s  %4s %-9s %5s %s\n", e.when.c_str(),
                  e.driver.c_str(), e.edge.c_str(), e.lane, e.pos_m,
                  std::string(ToString(e.facts.weather)).c_str(), Fmt(e.facts.visibility_m).c_str(),
                  Fmt(e.recommended_mph).c_str(), e.decision.empty() ? "-" : e.decision.c_str(),
                  Fmt(e.final_mph).c_str(), e.executed ? "yes" : "no");
    }
  }
  if (!g.json) std::printf("%zu rows\n", rows->size());
  return kExitOk;
}

nlohmann::json StatsJson(const MemoryStats& s) {
  return {{"path", s.path},
          {"scenes", s.scenes},
          {"recommendations", s.recommendations},
          {"confirmations", s.confirmations},
          {"commands", s.commands},
          {"drivers", s.drivers},
          {"vehicle_id", s.vehicle_id},
          {"outbox_pending", s.outbox_pending},
          {"index", s.index_kind},
          {"index_rows", s.index_rows},
          {"index_path", s.index_path},
          {"db_bytes", s.db_bytes},
          {"index_bytes", s.index_bytes},
          {"last_rebuild", s.last_rebuild},
          {"last_rebuild_ms", std::round(s.last_rebuild_ms * 10) / 10},
          {"last_rebuild_reason", s.last_rebuild_reason},
          {"schema_version", s.schema_version},
          {"embedding_version", s.embedding_version}};
}

int PrintStats(const GlobalOptions& g, SceneMemory& m) {
  Result<MemoryStats> s = m.Stats();
  if (!s.ok()) return Fail(s.status().message());
  if (g.json) {
    std::cout << StatsJson(*s).dump() << "\n";
    return kExitOk;
  }
  std::printf("database     %s (%.1f KiB, schema %d)\n", s->path.c_str(), s->db_bytes / 1024.0,
              s->schema_version);
  std::printf("rows         %lld scenes, %lld recommendations, %lld decisions, %lld commands\n",
              s->scenes, s->recommendations, s->confirmations, s->commands);
  std::printf("drivers      %lld (this vehicle: %s)\n", s->drivers, s->vehicle_id.c_str());
  std::printf("index        %s, %lld rows, %.1f KiB (%s, embedding v%d)\n", s->index_kind.c_str(),
              s->index_rows, s->index_bytes / 1024.0, s->index_path.c_str(), s->embedding_version);
  std::printf("last rebuild %s (%.1f ms, %s)\n",
              s->last_rebuild.empty() ? "never" : s->last_rebuild.c_str(), s->last_rebuild_ms,
              s->last_rebuild_reason.empty() ? "-" : s->last_rebuild_reason.c_str());
  return kExitOk;
}

int RunStats(const GlobalOptions& g) {
  Result<std::unique_ptr<SceneMemory>> m = OpenMemory(g, nullptr);
  if (!m.ok()) return Fail(m.status().message());
  return PrintStats(g, **m);
}

int RunRebuild(const GlobalOptions& g) {
  Result<std::unique_ptr<SceneMemory>> m = OpenMemory(g, nullptr);
  if (!m.ok()) return Fail(m.status().message());
  if (Status s = (*m)->RebuildIndex(); !s.ok()) return Fail(s.message());
  return PrintStats(g, **m);
}

int RunBench(const GlobalOptions& g, const BenchOptions& o) {
  MemoryBenchOptions b;
  b.rows = o.rows;
  b.queries = o.queries;
  b.dir = o.dir;
  b.keep = o.keep;
  // One line on stderr, redrawn (stdout keeps only the result).
  std::string last;
  b.progress = [&last](const std::string& phase, long long done, long long total) {
    std::string line = "scadas memory bench: " + phase;
    if (total > 0) {
      line += " " + std::to_string(done * 100 / total) + "% (" + std::to_string(done) + " / " +
              std::to_string(total) + ")";
    } else {
      line += "...";
    }
    const size_t width = std::max(line.size(), last.size());
    std::cerr << "\r" << line << std::string(width - line.size(), ' ') << std::flush;
    last = line;
  };
  Result<MemoryBenchResult> r = RunMemoryBench(b);
  if (!last.empty()) std::cerr << "\n";
  if (!r.ok()) return Fail(r.status().message());
  auto round = [](double v, double f) { return std::round(v * f) / f; };
  nlohmann::json j = {{"rows", r->rows},
                      {"insert_per_s", round(r->insert_per_s, 1)},
                      {"p50_ms", round(r->p50_ms, 1000)},
                      {"p99_ms", round(r->p99_ms, 1000)},
                      {"p99_cpu_ms", round(r->p99_cpu_ms, 1000)},
                      {"frame_ms", round(r->frame_ms, 1000)},
                      {"turn_p99_ms", round(r->turn_p99_ms, 1000)},
                      {"recall_at_10", round(r->recall_at_10, 1000)},
                      {"rss_mb", round(r->rss_mb, 10)},
                      {"rss_file_mb", round(r->rss_file_mb, 10)},
                      {"index", r->index},
                      {"index_build_s", round(r->index_build_s, 100)}};
  if (g.json) {
    std::cout << j.dump() << "\n";
  } else {
    std::cout << j.dump(2) << "\n";
  }
  return kExitOk;
}

}  // namespace

void RegisterMemory(CLI::App& app, const GlobalOptions& g,
                    std::vector<std::pair<CLI::App*, Runner>>* runners) {
  CLI::App* mem = app.add_subcommand(
      "memory", "Audit the driver's history and check the scene memory (--memory PATH)");
  mem->require_subcommand(1);

  auto audit = std::make_shared<AuditOptions>();
  CLI::App* a =
      mem->add_subcommand("audit",
                          "The recommendations and decisions of the driver at the wheel "
                          "(--driver; default \"default\"), newest first, with the driver column");
  a->add_option("--weather", audit->weather,
                "Only scenes in this weather: " + JoinWeatherWords(", ", ", "));
  a->add_option("--road", audit->road, "Only this road type: highway, urban");
  a->add_option("--since", audit->since,
                "Only since this time: ISO-8601 (2026-12-01T08:00) or an age (7d, 24h)");
  a->add_option("--limit", audit->limit, "At most this many rows")
      ->check(CLI::Range(1, 1'000'000))
      ->capture_default_str();
  runners->emplace_back(a, [&g, audit] { return RunAudit(g, *audit); });

  CLI::App* s = mem->add_subcommand(
      "stats", "Rows, drivers and the vehicle id, index kind, size on disk, last index rebuild");
  runners->emplace_back(s, [&g] { return RunStats(g); });

  CLI::App* r =
      mem->add_subcommand("rebuild-index", "Rebuild the faiss index from the SQLite database");
  runners->emplace_back(r, [&g] { return RunRebuild(g); });

  auto bench = std::make_shared<BenchOptions>();
  CLI::App* b = mem->add_subcommand(
      "bench", "Insert N synthetic scenes into a scratch database and time queries");
  b->add_option("--rows", bench->rows, "Rows to insert")
      ->check(CLI::Range(1LL, 100'000'000LL))
      ->capture_default_str();
  b->add_option("--queries", bench->queries, "Queries to time")
      ->check(CLI::Range(1, 1'000'000))
      ->capture_default_str();
  b->add_option("--dir", bench->dir, "Scratch directory (default: a temporary one, removed after)");
  b->add_flag("--keep", bench->keep,
              "Keep DIR/bench.db afterwards (to try stats or rebuild-index)");
  runners->emplace_back(b, [&g, bench] { return RunBench(g, *bench); });
}

}  // namespace scadas::cli
