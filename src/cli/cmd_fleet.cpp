// scadas fleet init|audit|stats|bench|sync: the operator's view of the fleet database
// (--fleet URL or SCADAS_FLEET_URL; the password from PGPASSWORD, PGPASSFILE
// or SCADAS_FLEET_PASSWORD_FILE, never printed).
#include <chrono>
#include <cstdio>
#include <iostream>
#include <memory>
#include <nlohmann/json.hpp>

#include "cli_common.hpp"
#include "scadas/core/road_conditions.hpp"
#include "scadas/fleet/fleet_audit.hpp"
#include "scadas/fleet/fleet_bench.hpp"
#include "scadas/fleet/fleet_init.hpp"
#include "scadas/fleet/fleet_replicator.hpp"
#include "scadas/fleet/fleet_url.hpp"
#include "scadas/memory/memory_outbox.hpp"
#include "stop_signals.hpp"

namespace scadas::cli {
namespace {

using nlohmann::json;

struct FleetAuditArgs {
  std::string place, weather, light;
  int k = 5;
};

std::string Mph(double v) {
  char b[32];
  std::snprintf(b, sizeof b, "%.0f", v);
  return b;
}

// "EDGE@POS" -> the query's edge and position.
bool ParsePlace(const std::string& place, FleetAuditQuery* q) {
  size_t at = place.rfind('@');
  if (at == std::string::npos || at == 0) return false;
  q->edge = place.substr(0, at);
  try {
    size_t used = 0;
    q->pos_m = std::stod(place.substr(at + 1), &used);
    return used == place.size() - at - 1;
  } catch (...) {
    return false;
  }
}

json AuditJson(const FleetPlaceAudit& a) {
  json j = {{"edge", a.edge},
            {"pos_bucket", a.pos_bucket},
            {"weather", a.weather},
            {"light", a.light},
            {"drivers", a.drivers},
            {"shown", a.shown},
            {"recommending_vehicles", a.recommending_vehicles}};
  if (a.shown) {
    j["median_mph"] = a.median_mph;
    j["p25_mph"] = a.p25_mph;
    j["p75_mph"] = a.p75_mph;
    json h = json::array();
    for (auto [mph, n] : a.histogram) h.push_back({{"mph", mph}, {"drivers", n}});
    j["histogram"] = h;
  }
  if (a.recommending_vehicles > 0) {
    j["recommended_min_mph"] = a.recommended_min_mph;
    j["recommended_max_mph"] = a.recommended_max_mph;
  }
  return j;
}

void PrintAudit(const FleetPlaceAudit& a, int k) {
  std::cout << a.edge << " bucket " << a.pos_bucket << ", " << a.weather << ", " << a.light << ": ";
  if (!a.shown) {
    std::cout << a.drivers << " driver(s), below k = " << k << ": choices not shown\n";
  } else {
    std::cout << a.drivers << " drivers, median " << Mph(a.median_mph) << " mph (p25 "
              << Mph(a.p25_mph) << ", p75 " << Mph(a.p75_mph) << ")\n";
    for (auto [mph, n] : a.histogram) {
      std::printf("  %3d-%-3d mph  %-40s %d\n", mph, mph + 4,
                  std::string(std::min(n, 40), '#').c_str(), n);
    }
    std::fflush(stdout);
  }
  if (a.recommending_vehicles > 0) {
    std::cout << "  the agent recommended " << Mph(a.recommended_min_mph) << ".."
              << Mph(a.recommended_max_mph) << " mph on " << a.recommending_vehicles
              << " vehicle(s)\n";
  }
}

int RunFleetAudit(const GlobalOptions& g, const std::string& url, const FleetAuditArgs& args) {
  FleetAuditQuery q;
  if (!ParsePlace(args.place, &q)) return Fail("--place wants EDGE@POS, e.g. e12@130");
  q.k = args.k;
  if (!args.weather.empty()) {
    Weather w;
    if (!ParseWeather(args.weather, &w))
      return Fail("--weather: " + JoinWeatherWords(", ", " or "));
    q.weather = w;
  }
  if (!args.light.empty()) {
    Light l;
    if (!ParseLight(args.light, &l)) return Fail("--light: day or night");
    q.light = l;
  }
  Result<std::vector<FleetPlaceAudit>> r = AuditFleetPlace(url, q);
  if (!r.ok()) return Fail(r.status().message());
  if (g.json) {
    json all = json::array();
    for (const auto& a : *r) all.push_back(AuditJson(a));
    std::cout << json{{"place", args.place}, {"k", q.k}, {"conditions", all}}.dump() << "\n";
    return kExitOk;
  }
  if (r->empty()) std::cout << "no fleet rows at " << args.place << " in these conditions\n";
  for (const auto& a : *r) PrintAudit(a, q.k);
  return kExitOk;
}

int RunFleetStats(const GlobalOptions& g, const std::string& url) {
  Result<FleetStats> r = ReadFleetStats(url);
  if (!r.ok()) return Fail(r.status().message());
  const FleetStats& s = *r;
  json worst = json::array();
  for (const auto& w : s.worst) {
    worst.push_back({{"edge", w.edge},
                     {"pos_bucket", w.pos_bucket},
                     {"weather", w.weather},
                     {"light", w.light},
                     {"vehicles", w.vehicles},
                     {"min_mph", w.min_mph},
                     {"max_mph", w.max_mph}});
  }
  if (g.json) {
    std::cout << json{{"schema_version", s.schema_version},
                      {"scenes", s.scenes},
                      {"recommendations", s.recommendations},
                      {"decisions", s.decisions},
                      {"commands", s.commands},
                      {"vehicles", s.vehicles},
                      {"drivers", s.drivers},
                      {"places", s.places},
                      {"compared_places", s.compared_places},
                      {"inconsistent_places", s.inconsistent_places},
                      {"worst", worst}}
                     .dump()
              << "\n";
    return kExitOk;
  }
  std::cout << "fleet schema v" << s.schema_version << ": " << s.scenes << " scenes, "
            << s.recommendations << " recommendations, " << s.decisions << " decisions, "
            << s.commands << " commands\n"
            << s.vehicles << " vehicles, " << s.drivers << " drivers, " << s.places << " places\n"
            << "consistency: " << s.inconsistent_places << " of " << s.compared_places
            << " places and conditions recommended by 2+ vehicles got different speeds\n";
  for (const auto& w : s.worst) {
    std::cout << "  " << w.edge << " bucket " << w.pos_bucket << ", " << w.weather << ", "
              << w.light << ": " << Mph(w.min_mph) << ".." << Mph(w.max_mph) << " mph on "
              << w.vehicles << " vehicles\n";
  }
  return kExitOk;
}

// `scadas fleet init`: stdout is SQL (what is not a statement is a comment),
// so the logins can go straight to psql.
int RunFleetInit(const GlobalOptions& g, const std::string& url, const FleetInitOptions& o) {
  Result<FleetInitReport> r = InitFleet(url, o);
  if (!r.ok()) return Fail(r.status().message());
  const FleetInitReport& f = *r;
  if (g.json) {
    json logins = json::array();
    for (const FleetLogin& l : f.logins) {
      logins.push_back({{"kind", l.kind},
                        {"login", l.login},
                        {"group", l.group},
                        {"exists", l.exists},
                        {"sql", l.sql}});
    }
    std::cout << json{{"target", FleetTarget(url)},         {"user", f.user},
                      {"version_before", f.version_before}, {"schema_version", f.version},
                      {"up_to_date", f.up_to_date()},       {"logins", logins}}
                     .dump()
              << "\n";
    return kExitOk;
  }
  std::cout << "-- " << FleetTarget(url) << ": ";
  if (f.up_to_date()) {
    std::cout << "the fleet schema is up to date (version " << f.version << "); nothing changed\n";
  } else if (f.version_before == 0) {
    std::cout << "fleet schema created at version " << f.version << " (as " << f.user << ")\n";
  } else {
    std::cout << "fleet schema migrated from version " << f.version_before << " to " << f.version
              << " (as " << f.user << ")\n";
  }
  std::cout << "-- A login per car, driver and operator: run these as a superuser (or a role\n"
               "-- with CREATEROLE), e.g. in sudo -u postgres psql. The passwords are new\n"
               "-- each run; --car, --driver and --operator name the logins.\n";
  for (const FleetLogin& l : f.logins) {
    std::cout << "-- " << l.what << "\n";
    if (l.exists) std::cout << "--   " << l.login << " is there already, in " << l.group << "\n";
    for (const std::string& line : l.sql) std::cout << line << "\n";
  }
  return kExitOk;
}

int RunFleetBenchCommand(const GlobalOptions& g, const std::string& url,
                         const FleetBenchOptions& o) {
  std::cerr << "fleet bench: " << o.vehicles << " vehicles x " << o.drivers
            << " drivers; this takes a while at 10M rows\n";
  Result<FleetBenchReport> r = RunFleetBench(url, o);
  if (!r.ok()) return Fail(r.status().message());
  const FleetBenchReport& b = *r;
  json lookups = json::array();
  for (const auto& l : b.lookups) {
    lookups.push_back({{"rows", l.rows},
                       {"load_s", l.load_s},
                       {"p50_ms", l.p50_ms},
                       {"p99_ms", l.p99_ms},
                       {"summaries_per_lookup", l.summaries_per_lookup}});
  }
  if (g.json) {
    std::cout << json{{"vehicles", b.vehicles},
                      {"drivers_per_vehicle", b.drivers},
                      {"live_rows", b.live_rows},
                      {"lag_p50_ms", b.lag_p50_ms},
                      {"lag_p99_ms", b.lag_p99_ms},
                      {"lag_max_ms", b.lag_max_ms},
                      {"drained_rows", b.drained_rows},
                      {"drain_s", b.drain_s},
                      {"write_rows_per_s", b.write_rows_per_s},
                      {"lookups", lookups}}
                     .dump()
              << "\n";
    return kExitOk;
  }
  std::printf("replication lag (%lld live rows): p50 %.1f ms, p99 %.1f ms, max %.1f ms\n",
              b.live_rows, b.lag_p50_ms, b.lag_p99_ms, b.lag_max_ms);
  std::printf("write rate: %lld rows in %.2f s = %.0f rows/s\n", b.drained_rows, b.drain_s,
              b.write_rows_per_s);
  for (const auto& l : b.lookups) {
    std::printf("lookup at %lld rows: p50 %.2f ms, p99 %.2f ms (%.1f summaries; load %.1f s)\n",
                l.rows, l.p50_ms, l.p99_ms, l.summaries_per_lookup, l.load_s);
  }
  return kExitOk;
}

// `scadas fleet sync`: this car's outbox sent and the fleet's knowledge of
// its places pulled down, once, then exit: what a car that was offline runs
// when it is back (chat, replay and serve do the same in the background).
int RunFleetSync(const GlobalOptions& g, const std::string& url, double timeout_s) {
  Result<std::unique_ptr<SceneMemory>> memory = OpenMemory(g, nullptr);  // migrates an old file
  if (!memory.ok()) return Fail(memory.status().message());
  Result<std::unique_ptr<MemoryOutbox>> outbox = MemoryOutbox::Open(g.MemoryPath());
  if (!outbox.ok()) return Fail(outbox.status().message());
  FleetReplicatorOptions options;
  options.url = url;
  Result<std::unique_ptr<FleetReplicator>> r =
      FleetReplicator::Create(std::move(*outbox), std::move(options));
  if (!r.ok()) return Fail(r.status().message());
  // Ctrl-C ends the wait like the timeout does: what got through stays
  // acknowledged, the rest waits in the outbox, and the summary says so.
  InstallStopSignals();
  (*r)->Start();
  const auto deadline = std::chrono::steady_clock::now() +
                        std::chrono::milliseconds(static_cast<long long>(timeout_s * 1000));
  ReplicationProgress p = (*r)->Progress();
  while (std::chrono::steady_clock::now() < deadline) {
    p = (*r)->Progress();
    if (p.lag_rows == 0 && p.summary_pulls > 0) break;
    if (WaitForStop(std::chrono::milliseconds(50))) break;
  }
  (*r)->Stop();
  if (StopRequested()) std::cerr << "scadas fleet sync: stopped by " << StopSignalName() << "\n";
  p = (*r)->Progress();
  const bool synced = p.lag_rows == 0 && p.summary_pulls > 0;
  if (g.json) {
    std::cout << json{{"synced", synced},           {"target", FleetTarget(url)},
                      {"acked_seq", p.acked_seq},   {"last_seq", p.last_seq},
                      {"waiting_rows", p.lag_rows}, {"rows_sent", p.rows_sent},
                      {"rows_added", p.rows_added}, {"summary_pulls", p.summary_pulls},
                      {"error", p.last_error}}
                     .dump()
              << "\n";
  } else {
    std::printf(
        "fleet sync to %s: %lld rows sent (%lld new to the fleet), %lld waiting%s\n",
        FleetTarget(url).c_str(), p.rows_sent, p.rows_added, p.lag_rows,
        p.summary_pulls > 0 ? "; the fleet's summaries of this car's places pulled down" : "");
    if (!synced && !p.last_error.empty()) std::printf("last error: %s\n", p.last_error.c_str());
  }
  return synced ? kExitOk : 1;
}

}  // namespace

void RegisterFleet(CLI::App& app, const GlobalOptions& g,
                   std::vector<std::pair<CLI::App*, Runner>>* runners) {
  CLI::App* fleet = app.add_subcommand(
      "fleet",
      "Set up the fleet database and the operator's view of it (--fleet URL or SCADAS_FLEET_URL)");
  fleet->require_subcommand(1);
  fleet->fallthrough();  // --fleet after audit|stats|bench too
  // --fleet is a global option (main.cpp): the car's commands replicate to it.
  auto with_url = [&g](std::function<int(const std::string&)> body) {
    return [&g, body] {
      std::optional<std::string> url = FleetUrlFrom(g.fleet_url);
      if (!url) return Fail("no fleet database: --fleet URL or SCADAS_FLEET_URL");
      return body(*url);
    };
  };

  auto init = std::make_shared<FleetInitOptions>();
  CLI::App* i = fleet->add_subcommand(
      "init",
      "Create or migrate the fleet schema (as the database's owner) and print the SQL that "
      "creates a car's, a driver's and an operator's login");
  i->add_option("--car", init->car, "The car's login in the printed SQL")->capture_default_str();
  i->add_option("--driver", init->driver,
                "The driver's login, mapped to the driver id of that name (the car's --driver)")
      ->capture_default_str();
  i->add_option("--operator", init->operator_login, "The operator's login")->capture_default_str();
  runners->emplace_back(
      i, with_url([&g, init](const std::string& u) { return RunFleetInit(g, u, *init); }));

  auto audit = std::make_shared<FleetAuditArgs>();
  CLI::App* a = fleet->add_subcommand(
      "audit",
      "Drivers' choices at a place (median, quartiles, 5 mph histogram) and the spread "
      "of the agent's recommendations across vehicles");
  a->add_option("--place", audit->place, "EDGE@POS (metres along the edge)")->required();
  a->add_option("--weather", audit->weather,
                JoinWeatherWords(", ", " or ") + " (default: every weather)");
  a->add_option("--light", audit->light, "day or night (default: both)");
  a->add_option("--k", audit->k, "Show choices only from this many distinct drivers")
      ->check(CLI::Range(2, 1000))
      ->capture_default_str();
  runners->emplace_back(
      a, with_url([&g, audit](const std::string& u) { return RunFleetAudit(g, u, *audit); }));

  CLI::App* s = fleet->add_subcommand(
      "stats", "Rows per table, vehicles, drivers, places, and where vehicles' agents disagree");
  runners->emplace_back(s, with_url([&g](const std::string& u) { return RunFleetStats(g, u); }));

  auto sync_timeout = std::make_shared<double>(30);
  CLI::App* y = fleet->add_subcommand(
      "sync",
      "Send this car's memory (--memory) to the fleet and pull down what the fleet knows "
      "about its places, then exit (exit 1 if not all of it got through in --timeout)");
  y->add_option("--timeout", *sync_timeout, "Seconds to keep trying")
      ->check(CLI::Range(1.0, 3600.0))
      ->capture_default_str();
  runners->emplace_back(y, with_url([&g, sync_timeout](const std::string& u) {
                          return RunFleetSync(g, u, *sync_timeout);
                        }));

  auto bench = std::make_shared<FleetBenchOptions>();
  CLI::App* b = fleet->add_subcommand(
      "bench", "A synthetic fleet in a scratch database: write rate, replication lag, lookup p99");
  b->add_option("--vehicles", bench->vehicles)->check(CLI::Range(1, 200))->capture_default_str();
  b->add_option("--drivers", bench->drivers, "Per vehicle")
      ->check(CLI::Range(1, 100))
      ->capture_default_str();
  b->add_option("--turns", bench->turns, "Live turns per vehicle")
      ->check(CLI::Range(1, 100'000))
      ->capture_default_str();
  b->add_option("--drain-rows", bench->drain_rows, "Rows per vehicle drained at once")
      ->check(CLI::Range(3, 10'000'000))
      ->capture_default_str();
  b->add_option("--rows", bench->lookup_rows, "Fleet rows to time the lookup at")
      ->delimiter(',')
      ->capture_default_str();
  b->add_option("--lookup-edges", bench->lookup_edges, "Edges the bulk rows spread over")
      ->check(CLI::Range(1, 10'000'000))
      ->capture_default_str();
  b->add_option("--route-edges", bench->route_edges, "Edges one lookup asks for")
      ->check(CLI::Range(1, 1000))
      ->capture_default_str();
  b->add_option("--lookups", bench->lookups)->check(CLI::Range(1, 100'000))->capture_default_str();
  b->add_flag("--keep", bench->keep, "Keep the scratch database");
  runners->emplace_back(b, with_url([&g, bench](const std::string& u) {
                          return RunFleetBenchCommand(g, u, *bench);
                        }));
}

}  // namespace scadas::cli
