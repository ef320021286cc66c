#include "fleet_rows.hpp"

#include <algorithm>
#include <cmath>
#include <nlohmann/json.hpp>

#include "scadas/core/scene.hpp"
#include "scadas/memory/scene_memory.hpp"

namespace scadas {
namespace {

using nlohmann::json;

enum class Col { kText, kInt, kReal, kBool, kJson };
struct Column {
  const char* name;
  Col type;
};

// The payload fields of each kind (memory_outbox.hpp), with their types;
// vehicle, seq, local_id and driver come from the outbox row itself.
const std::vector<Column>& ColumnsOf(OutboxKind kind) {
  static const std::vector<Column> kScene = {
      {"time", Col::kText},      {"route", Col::kText},   {"edge", Col::kText},
      {"lane", Col::kInt},       {"pos_m", Col::kReal},   {"pos_bucket", Col::kInt},
      {"road_type", Col::kText}, {"weather", Col::kText}, {"visibility_m", Col::kReal},
      {"traffic", Col::kText},   {"light", Col::kText}};
  static const std::vector<Column> kRecommendation = {
      {"time", Col::kText},      {"scene_id", Col::kInt},  {"edge", Col::kText},
      {"lane", Col::kInt},       {"pos_m", Col::kReal},    {"pos_bucket", Col::kInt},
      {"road_type", Col::kText}, {"weather", Col::kText},  {"visibility_m", Col::kReal},
      {"light", Col::kText},     {"function", Col::kText}, {"arguments", Col::kJson},
      {"speed_mph", Col::kReal}, {"reason", Col::kText}};
  static const std::vector<Column> kDecision = {
      {"time", Col::kText},      {"recommendation_id", Col::kInt},
      {"scene_id", Col::kInt},   {"edge", Col::kText},
      {"lane", Col::kInt},       {"pos_m", Col::kReal},
      {"pos_bucket", Col::kInt}, {"road_type", Col::kText},
      {"weather", Col::kText},   {"visibility_m", Col::kReal},
      {"light", Col::kText},     {"recommended_mph", Col::kReal},
      {"decision", Col::kText},  {"final_mph", Col::kReal}};
  static const std::vector<Column> kCommand = {
      {"time", Col::kText},     {"recommendation_id", Col::kInt},
      {"function", Col::kText}, {"arguments", Col::kJson},
      {"ok", Col::kBool},       {"error", Col::kText}};
  switch (kind) {
    case OutboxKind::kScene:
      return kScene;
    case OutboxKind::kRecommendation:
      return kRecommendation;
    case OutboxKind::kDecision:
      return kDecision;
    case OutboxKind::kCommand:
      return kCommand;
  }
  return kScene;
}

// The field as its column's type, or null.
json Typed(const json& v, Col type) {
  switch (type) {
    case Col::kText:
      return v.is_string() ? v : json();
    case Col::kInt:
      if (v.is_number_integer()) return v;
      if (v.is_number() && std::isfinite(v.get<double>())) return std::llround(v.get<double>());
      return json();
    case Col::kReal:
      return v.is_number() ? v : json();
    case Col::kBool:
      return v.is_boolean() ? v : json();
    case Col::kJson:
      return v.is_object() || v.is_array() ? v : json();
  }
  return json();
}

json Columns(const OutboxRow& row) {
  json out = {{"vehicle", row.vehicle}, {"seq", row.seq}, {"local_id", row.local_id}};
  json payload = json::parse(row.payload, nullptr, /*allow_exceptions=*/false);
  if (!payload.is_object()) payload = json::object();
  std::string driver = row.driver;
  if (driver.empty() && payload.contains("driver") && payload["driver"].is_string()) {
    driver = payload["driver"].get<std::string>();
  }
  out["driver"] = driver.empty() ? std::string(kDefaultDriver) : driver;
  for (const Column& c : ColumnsOf(row.kind)) {
    auto it = payload.find(c.name);
    out[c.name] = it == payload.end() ? json() : Typed(*it, c.type);
  }
  // An anchor without its bucket: the car's own bucketing.
  if (out.contains("pos_bucket") && out["pos_bucket"].is_null() && out["pos_m"].is_number()) {
    out["pos_bucket"] =
        static_cast<long long>(std::floor(out["pos_m"].get<double>() / kPositionBucketM));
  }
  return out;
}

// insufficient_privilege from fleet_append (a vehicle this login may not
// write, or a login that may not append at all) is the fleet's answer every
// time, not a glitch: kFailedPrecondition, so the replicator says so.
Status Refusal(const Status& s) {
  if (s.message().find("[SQLSTATE 42501]") == std::string::npos) return s;
  return Status::FailedPrecondition("the fleet refused this car's rows: " + s.message());
}

}  // namespace

std::vector<FleetBatch> FleetBatches(const std::vector<OutboxRow>& rows) {
  std::vector<std::pair<OutboxKind, json>> groups;
  for (const OutboxRow& row : rows) {
    auto it = std::find_if(groups.begin(), groups.end(),
                           [&](const auto& g) { return g.first == row.kind; });
    if (it == groups.end()) it = groups.insert(groups.end(), {row.kind, json::array()});
    it->second.push_back(Columns(row));
  }
  std::vector<FleetBatch> out;
  for (const auto& [kind, array] : groups) {
    out.push_back({std::string(ToString(kind)), array.dump(), static_cast<int>(array.size())});
  }
  return out;
}

Result<long long> AppendBatches(PgConnection& conn, const std::vector<FleetBatch>& batches,
                                std::chrono::milliseconds timeout) {
  if (Status s = conn.Exec("BEGIN", {}, timeout); !s.ok()) return s;
  long long added = 0;
  for (const FleetBatch& b : batches) {
    Result<PgResult> r =
        conn.Query("SELECT fleet_append($1, $2::jsonb)", {b.kind, b.rows}, timeout);
    if (!r.ok()) return Refusal(r.status());
    added += r->GetInt(0, 0);
  }
  if (Status s = conn.Exec("COMMIT", {}, timeout); !s.ok()) return s;
  return added;
}

std::string PgTextArray(const std::vector<std::string>& items) {
  std::string out = "{";
  for (size_t i = 0; i < items.size(); ++i) {
    if (i) out += ',';
    out += '"';
    for (char ch : items[i]) {
      if (ch == '"' || ch == '\\') out += '\\';
      out += ch;
    }
    out += '"';
  }
  return out + "}";
}

Result<std::vector<FleetPlaceSummary>> PullPlaceSummaries(PgConnection& conn,
                                                          const std::vector<std::string>& edges,
                                                          int k) {
  Result<PgResult> r = conn.Query(
      "SELECT edge, pos_bucket, weather, light, drivers, median_mph, p25_mph, p75_mph, "
      "to_char(now() AT TIME ZONE 'UTC', 'YYYY-MM-DD\"T\"HH24:MI:SS\"Z\"') "
      "FROM fleet_place_summaries($1::text[], $2::int)",
      {PgTextArray(edges), std::to_string(k)});
  if (!r.ok()) return r.status();
  std::vector<FleetPlaceSummary> out;
  for (int i = 0; i < r->rows(); ++i) {
    FleetPlaceSummary s;
    s.edge = r->Get(i, 0);
    s.pos_bucket = r->GetInt(i, 1);
    if (!ParseWeather(r->Get(i, 2), &s.weather)) s.weather = Weather::kUnknown;
    if (!ParseLight(r->Get(i, 3), &s.light)) s.light = Light::kUnknown;
    s.drivers = static_cast<int>(r->GetInt(i, 4));
    s.median_mph = r->GetDouble(i, 5);
    s.p25_mph = r->GetDouble(i, 6);
    s.p75_mph = r->GetDouble(i, 7);
    s.updated = r->Get(i, 8);
    out.push_back(std::move(s));
  }
  return out;
}

}  // namespace scadas
