#include "scadas/fleet/fleet_audit.hpp"

#include <cmath>
#include <map>

#include "fleet_connect.hpp"
#include "fleet_schema.hpp"
#include "scadas/memory/scene_memory.hpp"

namespace scadas {
namespace {

using Key = std::pair<std::string, std::string>;  // (weather, light)
using Audits = std::map<Key, FleetPlaceAudit>;

// The entry for the row's (weather, light) in columns 0 and 1.
FleetPlaceAudit& EntryFor(Audits& out, const PgResult& r, int row, const std::string& edge,
                          long long bucket) {
  FleetPlaceAudit& a = out[{r.Get(row, 0), r.Get(row, 1)}];
  a.edge = edge;
  a.pos_bucket = bucket;
  a.weather = r.Get(row, 0);
  a.light = r.Get(row, 1);
  return a;
}

std::optional<std::string> Text(const std::optional<Weather>& w) {
  if (!w) return std::nullopt;
  return std::string(ToString(*w));
}
std::optional<std::string> Text(const std::optional<Light>& l) {
  if (!l) return std::nullopt;
  return std::string(ToString(*l));
}

}  // namespace

Result<std::vector<FleetPlaceAudit>> AuditFleetPlace(const std::string& url,
                                                     const FleetAuditQuery& q) {
  Result<std::unique_ptr<PgConnection>> conn = ConnectFleet(url);
  if (!conn.ok()) return conn.status();
  if (Status s = RequireOperatorSchema(**conn); !s.ok()) return s;
  const long long bucket = static_cast<long long>(std::floor(q.pos_m / kPositionBucketM));
  const PgParams params = {q.edge, std::to_string(bucket), Text(q.weather), Text(q.light)};
  const std::string where =
      " WHERE edge = $1 AND pos_bucket = $2::bigint AND ($3::text IS NULL OR weather = $3) "
      "AND ($4::text IS NULL OR light = $4) ";
  Result<PgResult> dist = (*conn)->Query(
      "SELECT weather, light, count(*), percentile_cont(0.5) WITHIN GROUP (ORDER BY final_mph), "
      "percentile_cont(0.25) WITHIN GROUP (ORDER BY final_mph), "
      "percentile_cont(0.75) WITHIN GROUP (ORDER BY final_mph) "
      "FROM fleet_latest_choices" +
          where + "GROUP BY weather, light ORDER BY weather, light",
      params);
  if (!dist.ok()) return dist.status();
  Audits out;
  for (int i = 0; i < dist->rows(); ++i) {
    FleetPlaceAudit& a = EntryFor(out, *dist, i, q.edge, bucket);
    a.drivers = static_cast<int>(dist->GetInt(i, 2));
    a.shown = a.drivers >= q.k;
    if (!a.shown) continue;
    a.median_mph = dist->GetDouble(i, 3);
    a.p25_mph = dist->GetDouble(i, 4);
    a.p75_mph = dist->GetDouble(i, 5);
  }
  Result<PgResult> bins = (*conn)->Query(
      "SELECT weather, light, (floor(final_mph / 5) * 5)::int, count(*) FROM fleet_latest_choices" +
          where + "GROUP BY 1, 2, 3 ORDER BY 1, 2, 3",
      params);
  if (!bins.ok()) return bins.status();
  for (int i = 0; i < bins->rows(); ++i) {
    auto it = out.find({bins->Get(i, 0), bins->Get(i, 1)});
    if (it == out.end() || !it->second.shown) continue;
    it->second.histogram.emplace_back(static_cast<int>(bins->GetInt(i, 2)),
                                      static_cast<int>(bins->GetInt(i, 3)));
  }
  Result<PgResult> recs = (*conn)->Query(
      "SELECT weather, light, count(DISTINCT vehicle), min(speed_mph), max(speed_mph) "
      "FROM fleet_recommendations" +
          where + "AND speed_mph IS NOT NULL GROUP BY 1, 2",
      params);
  if (!recs.ok()) return recs.status();
  for (int i = 0; i < recs->rows(); ++i) {
    FleetPlaceAudit& a = EntryFor(out, *recs, i, q.edge, bucket);
    a.recommending_vehicles = static_cast<int>(recs->GetInt(i, 2));
    a.recommended_min_mph = recs->GetDouble(i, 3);
    a.recommended_max_mph = recs->GetDouble(i, 4);
  }
  std::vector<FleetPlaceAudit> list;
  for (auto& [key, a] : out) list.push_back(std::move(a));
  return list;
}

Result<FleetStats> ReadFleetStats(const std::string& url) {
  Result<std::unique_ptr<PgConnection>> conn = ConnectFleet(url);
  if (!conn.ok()) return conn.status();
  FleetStats st;
  // The counts read version 2's tables and view (3 only binds logins to
  // vehicles), so an operator's newer scadas still counts a fleet its cars
  // have not migrated yet.
  if (Status s = RequireOperatorSchema(**conn, &st.schema_version); !s.ok()) return s;
  Result<PgResult> counts = (*conn)->Query(
      "SELECT (SELECT count(*) FROM fleet_scenes), (SELECT count(*) FROM fleet_recommendations), "
      "(SELECT count(*) FROM fleet_decisions), (SELECT count(*) FROM fleet_commands), "
      "(SELECT count(DISTINCT vehicle) FROM fleet_scenes), "
      "(SELECT count(DISTINCT CASE WHEN driver = 'default' THEN vehicle || ':default' "
      "  ELSE driver END) FROM fleet_scenes), "
      "(SELECT count(*) FROM (SELECT DISTINCT edge, pos_bucket FROM fleet_scenes) p)");
  if (!counts.ok()) return counts.status();
  st.scenes = counts->GetInt(0, 0);
  st.recommendations = counts->GetInt(0, 1);
  st.decisions = counts->GetInt(0, 2);
  st.commands = counts->GetInt(0, 3);
  st.vehicles = counts->GetInt(0, 4);
  st.drivers = counts->GetInt(0, 5);
  st.places = counts->GetInt(0, 6);
  Result<PgResult> spread = (*conn)->Query(
      "WITH per AS (SELECT edge, pos_bucket, weather, light, count(DISTINCT vehicle) AS vehicles, "
      "  min(speed_mph) AS lo, max(speed_mph) AS hi FROM fleet_recommendations "
      "  WHERE speed_mph IS NOT NULL GROUP BY 1, 2, 3, 4 HAVING count(DISTINCT vehicle) > 1) "
      "SELECT (SELECT count(*) FROM per), (SELECT count(*) FROM per WHERE lo <> hi), "
      "  edge, pos_bucket, weather, light, vehicles, lo, hi "
      "FROM per WHERE lo <> hi ORDER BY hi - lo DESC, edge, pos_bucket LIMIT 10");
  if (!spread.ok()) return spread.status();
  if (spread->rows() == 0) {
    Result<PgResult> compared = (*conn)->Query(
        "SELECT count(*) FROM (SELECT 1 FROM fleet_recommendations WHERE speed_mph IS NOT NULL "
        "GROUP BY edge, pos_bucket, weather, light HAVING count(DISTINCT vehicle) > 1) p");
    if (!compared.ok()) return compared.status();
    st.compared_places = compared->GetInt(0, 0);
  }
  for (int i = 0; i < spread->rows(); ++i) {
    st.compared_places = spread->GetInt(i, 0);
    st.inconsistent_places = spread->GetInt(i, 1);
    st.worst.push_back({spread->Get(i, 2), spread->GetInt(i, 3), spread->Get(i, 4),
                        spread->Get(i, 5), static_cast<int>(spread->GetInt(i, 6)),
                        spread->GetDouble(i, 7), spread->GetDouble(i, 8)});
  }
  return st;
}

}  // namespace scadas
