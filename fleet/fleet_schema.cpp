#include "fleet_schema.hpp"

#include <chrono>
#include <string>

namespace scadas {
namespace {

// Migrations can rewrite tables: give them longer than a replication batch.
constexpr std::chrono::milliseconds kMigrationTimeout{120'000};

// pg_advisory_xact_lock key: "scadas fleet schema".
constexpr const char* kLockKey = "7420135581";

Status Migrate(PgConnection& conn, int target) {
  if (Status s = conn.Exec("SELECT pg_advisory_xact_lock(" + std::string(kLockKey) + ")");
      !s.ok()) {
    return s;
  }
  if (Status s =
          conn.Exec("CREATE TABLE IF NOT EXISTS fleet_schema_version (version int NOT NULL)");
      !s.ok()) {
    return s;
  }
  // Read again under the lock: another car may have migrated meanwhile.
  Result<int> current = FleetSchemaVersion(conn);
  if (!current.ok()) return current.status();
  const auto& steps = FleetMigrations();
  for (int v = *current; v < target; ++v) {
    if (Status s = conn.Exec(steps[v], {}, kMigrationTimeout); !s.ok()) {
      return Status(s.code() == Status::Code::kUnavailable
                        ? s
                        : Status::Internal("migrating the fleet schema to version " +
                                           std::to_string(v + 1) + ": " + s.message()));
    }
  }
  if (target > *current) {
    return conn.Exec("DELETE FROM fleet_schema_version; INSERT INTO fleet_schema_version VALUES (" +
                     std::to_string(target) + ")");
  }
  return Status::Ok();
}

}  // namespace

Result<int> FleetSchemaVersion(PgConnection& conn) {
  Result<PgResult> exists = conn.Query("SELECT to_regclass('fleet_schema_version') IS NOT NULL");
  if (!exists.ok()) return exists.status();
  if (exists->Get(0, 0) != "t") return 0;
  Result<PgResult> v = conn.Query("SELECT coalesce(max(version), 0) FROM fleet_schema_version");
  if (!v.ok()) return v.status();
  return static_cast<int>(v->GetInt(0, 0));
}

Status RequireOperatorSchema(PgConnection& conn, int* version) {
  Result<int> v = FleetSchemaVersion(conn);
  if (!v.ok()) return v.status();
  if (version != nullptr) *version = *v;
  if (*v >= 2) return Status::Ok();
  return Status::FailedPrecondition(
      (*v == 0 ? std::string("this database has no fleet schema yet")
               : "this database's fleet schema is at version " + std::to_string(*v) +
                     ", too old to read") +
      ": run `scadas --fleet URL fleet init` as its owner (docs/fleet.md)");
}

Status MigrateFleetSchema(PgConnection& conn, int target) {
  if (target < 1 || target > kFleetSchemaVersion) {
    return Status::InvalidArgument("no fleet schema version " + std::to_string(target));
  }
  Result<int> current = FleetSchemaVersion(conn);
  if (!current.ok()) return current.status();
  if (*current > kFleetSchemaVersion) {
    return Status::FailedPrecondition("the fleet database is at schema version " +
                                      std::to_string(*current) + ", newer than this scadas (" +
                                      std::to_string(kFleetSchemaVersion) + "); upgrade scadas");
  }
  if (*current >= target) return Status::Ok();
  if (Status s = conn.Exec("BEGIN"); !s.ok()) return s;
  Status s = Migrate(conn, target);
  if (!s.ok()) {
    conn.Exec("ROLLBACK");  // best effort: a broken link rolls back by itself
    // A login without the rights (a car's) gets the same answer every time:
    // say who can fix it.
    if (s.message().find("[SQLSTATE 42501]") != std::string::npos) {
      return Status::FailedPrecondition(
          "the fleet database is at schema version " + std::to_string(*current) +
          " and this login may not migrate it to " + std::to_string(target) +
          ": the database's owner runs `scadas fleet init` (docs/fleet.md); " + s.message());
    }
    return s;
  }
  return conn.Exec("COMMIT");
}

}  // namespace scadas
