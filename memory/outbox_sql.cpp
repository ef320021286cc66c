#include "outbox_sql.hpp"

namespace scadas::memory {
namespace {

// The place and conditions of scene s, as every payload but a command's
// carries them.
constexpr const char* kPlaceFields =
    "'edge', s.edge, 'lane', s.lane, 'pos_m', s.pos_m, 'pos_bucket', s.pos_bucket, "
    "'road_type', s.road_type, 'weather', s.weather, 'visibility_m', s.visibility_m, "
    "'light', s.light";

}  // namespace

std::string OutboxInsertSql(OutboxKind kind, const std::string& where,
                            const std::string& driver_sql, const std::string& vehicle_sql) {
  const std::string head = "INSERT INTO outbox(kind, local_id, vehicle, driver, payload) SELECT '" +
                           std::string(ToString(kind)) + "', ";
  const std::string place = kPlaceFields;
  switch (kind) {
    case OutboxKind::kScene:
      return head +
             "s.id, s.vehicle, s.driver, json_object('driver', s.driver, 'vehicle', s.vehicle, "
             "'time', s.time, 'route', s.route, " +
             place + ", 'traffic', s.traffic) FROM scenes s WHERE " + where + " ORDER BY s.id";
    case OutboxKind::kRecommendation:
      return head +
             "r.id, s.vehicle, s.driver, json_object('driver', s.driver, 'vehicle', s.vehicle, "
             "'time', r.time, 'scene_id', r.scene_id, " +
             place +
             ", 'function', r.function, 'arguments', json(r.arguments), "
             "'speed_mph', r.speed_mph, 'reason', r.reason) "
             "FROM recommendations r JOIN scenes s ON s.id = r.scene_id WHERE " +
             where + " ORDER BY r.id";
    case OutboxKind::kDecision:
      return head +
             "c.id, s.vehicle, s.driver, json_object('driver', s.driver, 'vehicle', s.vehicle, "
             "'time', c.time, 'recommendation_id', c.recommendation_id, 'scene_id', s.id, " +
             place +
             ", 'recommended_mph', r.speed_mph, 'decision', c.decision, "
             "'final_mph', c.final_speed_mph) FROM confirmations c "
             "JOIN recommendations r ON r.id = c.recommendation_id "
             "JOIN scenes s ON s.id = r.scene_id WHERE " +
             where + " ORDER BY c.id";
    case OutboxKind::kCommand: {
      const std::string driver = "COALESCE(s.driver, " + driver_sql + ")";
      const std::string vehicle = "COALESCE(s.vehicle, " + vehicle_sql + ")";
      return head + "m.id, " + vehicle + ", " + driver + ", json_object('driver', " + driver +
             ", 'vehicle', " + vehicle +
             ", 'time', m.time, 'recommendation_id', m.recommendation_id, "
             "'function', m.function, 'arguments', json(m.arguments), "
             "'ok', json(CASE WHEN m.ok THEN 'true' ELSE 'false' END), 'error', m.error) "
             "FROM commands m LEFT JOIN recommendations r ON r.id = m.recommendation_id "
             "LEFT JOIN scenes s ON s.id = r.scene_id WHERE " +
             where + " ORDER BY m.id";
    }
  }
  return "";
}

}  // namespace scadas::memory
