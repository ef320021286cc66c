#include "scadas/fleet/fleet_bench.hpp"

#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <functional>
#include <random>
#include <thread>

#include "fleet_connect.hpp"
#include "fleet_schema.hpp"
#include "scadas/core/road_conditions.hpp"
#include "scadas/fleet/fleet_replicator.hpp"
#include "scadas/fleet/in_memory_source.hpp"

namespace scadas {
namespace {

// "(ARRAY['clear','rain','fog'])": the words as an SQL array literal (the
// table's own words, no quoting needed).
std::string SqlArray(const std::vector<std::string>& words) {
  std::string out = "(ARRAY[";
  for (size_t i = 0; i < words.size(); ++i) out += (i ? ",'" : "'") + words[i] + "'";
  return out + "])";
}

using Clock = std::chrono::steady_clock;
using std::chrono::milliseconds;

double Ms(Clock::duration d) { return std::chrono::duration<double, std::milli>(d).count(); }

double Percentile(std::vector<double> v, double p) {
  if (v.empty()) return 0;
  std::sort(v.begin(), v.end());
  return v[std::min(v.size() - 1, static_cast<size_t>(p * static_cast<double>(v.size())))];
}

struct Car {
  InMemorySource* source = nullptr;
  std::unique_ptr<FleetReplicator> replicator;
};

Result<std::vector<Car>> StartCars(const PgConnectOptions& db, const std::string& name, int n,
                                   int edges,
                                   const std::function<void(InMemorySource&, int)>& fill) {
  std::vector<Car> cars;
  for (int v = 0; v < n; ++v) {
    std::vector<std::string> route;
    for (int e = 0; e < edges; ++e) route.push_back("e" + std::to_string(e));
    auto source = std::make_unique<InMemorySource>(name + std::to_string(v), route);
    fill(*source, v);
    FleetReplicatorOptions o;
    o.url = db.url;
    o.password = db.password;
    o.idle_poll = milliseconds(5);
    o.migrate = false;
    o.stop_deadline = milliseconds(10'000);
    Car car{source.get(), nullptr};
    Result<std::unique_ptr<FleetReplicator>> r = FleetReplicator::Create(std::move(source), o);
    if (!r.ok()) return r.status();
    car.replicator = std::move(*r);
    cars.push_back(std::move(car));
  }
  for (Car& c : cars) c.replicator->Start();
  return cars;
}

// Live turns while replicating: the lag of every row.
Status MeasureLag(const PgConnectOptions& db, const FleetBenchOptions& o, FleetBenchReport* rep) {
  auto cars = StartCars(db, "live", o.vehicles, o.edges, [](InMemorySource&, int) {});
  if (!cars.ok()) return cars.status();
  // Lag is the steady state's: the cars connect before they write.
  for (Car& c : *cars) {
    for (int i = 0; i < 5000 && !c.replicator->Progress().connected; ++i) {
      std::this_thread::sleep_for(milliseconds(1));
    }
  }
  std::atomic<int> writing{o.vehicles};
  std::vector<std::thread> writers;
  for (int v = 0; v < o.vehicles; ++v) {
    writers.emplace_back([&, v] {
      std::mt19937 rng(v);
      for (int t = 0; t < o.turns; ++t) {
        std::string driver = "v" + std::to_string(v) + "d" + std::to_string(rng() % o.drivers);
        (*cars)[v].source->AppendTurn(driver, "e" + std::to_string(rng() % o.edges),
                                      25 + 5 * static_cast<double>(rng() % 4));
        (*cars)[v].replicator->Notify();
        std::this_thread::sleep_for(milliseconds(o.turn_interval_ms));
      }
      --writing;
    });
  }
  std::vector<double> lags;
  std::vector<long long> seen(o.vehicles, 0);
  const long long per_car = 3LL * o.turns;
  const Clock::time_point give_up = Clock::now() + std::chrono::minutes(5);
  for (bool done = false; !done && Clock::now() < give_up;) {
    done = writing == 0;
    for (int v = 0; v < o.vehicles; ++v) {
      long long acked = (*cars)[v].replicator->Progress().acked_seq;
      Clock::time_point now = Clock::now();
      for (long long s = seen[v] + 1; s <= acked; ++s) {
        lags.push_back(Ms(now - (*cars)[v].source->AppendedAt(s)));
      }
      seen[v] = std::max(seen[v], acked);
      done = done && seen[v] >= per_car;
    }
    std::this_thread::sleep_for(milliseconds(1));
  }
  for (auto& w : writers) w.join();
  for (Car& c : *cars) c.replicator->Stop();
  rep->live_rows = static_cast<long long>(lags.size());
  rep->lag_p50_ms = Percentile(lags, 0.5);
  rep->lag_p99_ms = Percentile(lags, 0.99);
  rep->lag_max_ms = Percentile(lags, 1.0);
  if (rep->live_rows < per_car * o.vehicles) {
    return Status::Unavailable("the live phase did not finish: " +
                               (*cars)[0].replicator->Progress().last_error);
  }
  return Status::Ok();
}

// Full outboxes drained at once: the write rate.
Status MeasureWriteRate(const PgConnectOptions& db, const FleetBenchOptions& o,
                        FleetBenchReport* rep) {
  const int turns = std::max(1, o.drain_rows / 3);
  Clock::time_point t0 = Clock::now();
  auto cars = StartCars(db, "drain", o.vehicles, o.edges, [&](InMemorySource& s, int v) {
    for (int t = 0; t < turns; ++t) {
      s.AppendTurn("v" + std::to_string(v) + "d" + std::to_string(t % o.drivers),
                   "e" + std::to_string(t % o.edges), 30);
    }
  });
  if (!cars.ok()) return cars.status();
  t0 = Clock::now();
  const long long per_car = 3LL * turns;
  for (Car& c : *cars) {
    while (c.replicator->Progress().acked_seq < per_car &&
           Clock::now() - t0 < std::chrono::minutes(10)) {
      std::this_thread::sleep_for(milliseconds(2));
    }
  }
  rep->drain_s = std::chrono::duration<double>(Clock::now() - t0).count();
  for (Car& c : *cars) c.replicator->Stop();
  rep->drained_rows = per_car * o.vehicles;
  rep->write_rows_per_s = static_cast<double>(rep->drained_rows) / rep->drain_s;
  return Status::Ok();
}

Status MeasureLookups(PgConnection& conn, const FleetBenchOptions& o, FleetBenchReport* rep) {
  std::mt19937 rng(7);
  for (long long target : o.lookup_rows) {
    Result<PgResult> have = conn.Query("SELECT count(*) FROM fleet_decisions");
    if (!have.ok()) return have.status();
    long long from = have->GetInt(0, 0);
    FleetLookupFigures f;
    f.rows = std::max(from, target);
    Clock::time_point t0 = Clock::now();
    if (target > from) {
      // 5000 drivers on 1000 vehicles, their choices 20..60 mph.
      Status s = conn.Exec(
          "INSERT INTO fleet_decisions (vehicle, seq, local_id, driver, time, edge, pos_bucket, "
          "weather, light, decision, final_mph) "
          "SELECT 'bulk' || (g % 1000), g, g, 'drv' || (g % 5000), "
          "  '2026-12-01T00:00:00Z', 'b' || floor(random() * $3::int)::int, "
          "  floor(random() * 20)::int, " +
              SqlArray(WeatherWords()) + "[1 + floor(random() * " + std::to_string(WeatherCount()) +
              ")::int], "
              "  " +
              SqlArray(LightWords()) + "[1 + floor(random() * " +
              std::to_string(LightTable().size()) +
              ")::int], 'accepted', "
              "  20 + 5 * floor(random() * 9) "
              "FROM generate_series($1::bigint, $2::bigint) g",
          {std::to_string(from + 1), std::to_string(target), std::to_string(o.lookup_edges)},
          milliseconds(3'600'000));
      if (!s.ok()) return s;
      // VACUUM sets the visibility map, so the covering place index serves
      // index-only scans (autovacuum does it on a live fleet).
      Status a = conn.Exec("VACUUM ANALYZE fleet_decisions", {}, milliseconds(1'800'000));
      if (!a.ok()) return a;
    }
    f.load_s = std::chrono::duration<double>(Clock::now() - t0).count();
    std::vector<double> times;
    double summaries = 0;
    for (int q = 0; q < o.lookups; ++q) {
      std::vector<std::string> route;
      for (int e = 0; e < o.route_edges; ++e) {
        route.push_back("b" + std::to_string(rng() % static_cast<unsigned>(o.lookup_edges)));
      }
      std::string arr = "{";
      for (size_t i = 0; i < route.size(); ++i) arr += (i ? "," : "") + route[i];
      Clock::time_point q0 = Clock::now();
      Result<PgResult> r = conn.Query("SELECT * FROM fleet_place_summaries($1::text[], 5)",
                                      {arr + "}"}, milliseconds(60'000));
      if (!r.ok()) return r.status();
      times.push_back(Ms(Clock::now() - q0));
      summaries += r->rows();
    }
    f.p50_ms = Percentile(times, 0.5);
    f.p99_ms = Percentile(times, 0.99);
    f.summaries_per_lookup = summaries / std::max(1, o.lookups);
    rep->lookups.push_back(f);
  }
  return Status::Ok();
}

}  // namespace

Result<FleetBenchReport> RunFleetBench(const std::string& url, const FleetBenchOptions& o) {
  Result<PgConnectOptions> server = FleetConnectOptions(url);
  if (!server.ok()) return server.status();
  Result<std::unique_ptr<PgConnection>> admin = PgConnection::Connect(*server);
  if (!admin.ok()) return admin.status();
  FleetBenchReport rep;
  rep.vehicles = o.vehicles;
  rep.drivers = o.drivers;
  rep.database = "scadas_fleet_bench_" + std::to_string(getpid());
  if (Status s = (*admin)->Exec("CREATE DATABASE " + rep.database); !s.ok()) return s;
  PgConnectOptions db = *server;
  db.dbname = rep.database;
  // The replicators take a URL: the scratch database's, as a conninfo.
  Status run = [&]() -> Status {
    Result<std::unique_ptr<PgConnection>> conn = PgConnection::Connect(db);
    if (!conn.ok()) return conn.status();
    if (Status s = MigrateFleetSchema(**conn); !s.ok()) return s;
    PgConnectOptions replicate = db;
    replicate.url =
        url +
        (url.find("://") != std::string::npos ? (url.find('?') == std::string::npos ? "?" : "&")
                                              : std::string(" ")) +
        "dbname=" + rep.database;
    if (Status s = MeasureLag(replicate, o, &rep); !s.ok()) return s;
    if (Status s = MeasureWriteRate(replicate, o, &rep); !s.ok()) return s;
    return MeasureLookups(**conn, o, &rep);
  }();
  if (!o.keep) (*admin)->Exec("DROP DATABASE IF EXISTS " + rep.database + " WITH (FORCE)");
  if (!run.ok()) return run;
  return rep;
}

}  // namespace scadas
