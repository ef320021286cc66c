#include "scadas/memory/audit_query.hpp"

#include <cctype>
#include <cstdlib>
#include <ctime>

#include "scadas/core/road_conditions.hpp"

namespace scadas {
namespace {

// "7d", "24h", "30m" before `now_s` (Unix seconds) as ISO-8601 UTC, or
// nullopt when `s` is not an age.
std::optional<std::string> AgeToIso(const std::string& s, double now_s) {
  if (s.empty()) return std::nullopt;
  const char unit = s.back();
  if (unit != 'd' && unit != 'h' && unit != 'm') return std::nullopt;
  char* end = nullptr;
  const double n = std::strtod(s.c_str(), &end);
  if (end != s.c_str() + s.size() - 1 || n < 0) return std::nullopt;
  const double secs = n * (unit == 'd' ? 86400 : unit == 'h' ? 3600 : 60);
  const std::time_t t = static_cast<std::time_t>(now_s) - static_cast<std::time_t>(secs);
  std::tm tm{};
  gmtime_r(&t, &tm);
  char buf[32];
  std::strftime(buf, sizeof buf, "%Y-%m-%dT%H:%M:%S", &tm);
  return std::string(buf);
}

}  // namespace

Result<AuditFilter> ParseAuditQuery(const AuditQueryText& q, const std::string& field_prefix,
                                    const Clock& clock) {
  AuditFilter f;
  f.limit = kDefaultAuditLimit;
  auto refuse = [&](const char* field, const std::string& value, const std::string& expected) {
    return Status::InvalidArgument(field_prefix + field + " " + value + ": " + expected);
  };
  if (q.weather) {
    Weather w;
    if (!ParseWeather(*q.weather, &w))
      return refuse("weather", *q.weather, "expected " + JoinWeatherWords(", ", " or "));
    f.weather = w;
  }
  if (q.road) {
    RoadType r;
    if (!ParseRoadType(*q.road, &r)) return refuse("road", *q.road, "expected highway or urban");
    f.road = r;
  }
  if (q.since && !q.since->empty()) {
    if (std::optional<std::string> iso = AgeToIso(*q.since, clock.WallSeconds())) {
      f.since = *iso;
    } else if (q.since->size() >= 4 && std::isdigit(static_cast<unsigned char>((*q.since)[0]))) {
      f.since = *q.since;
    } else {
      return refuse("since", *q.since,
                    "give an ISO time (2026-12-01T08:00) or an age (7d, 24h, 30m)");
    }
  }
  if (q.decided) f.decided_only = *q.decided != "0" && *q.decided != "false";
  if (q.limit) {
    char* end = nullptr;
    const long v = std::strtol(q.limit->c_str(), &end, 10);
    if (q.limit->empty() || *end != '\0' || v < 1 || v > 10000)
      return refuse("limit", *q.limit, "expected an integer 1..10000");
    f.limit = static_cast<int>(v);
  }
  return f;
}

}  // namespace scadas
