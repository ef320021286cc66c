// The fleet database's schema and its migrations.
//
// fleet_schema_version holds the version; MigrateFleetSchema() brings a
// database up to it inside one transaction, under an advisory lock, so two
// cars starting at once do not both migrate (the second waits, then finds it
// done). A car whose role may not create tables still starts when the schema
// is already current (that check needs only SELECT on fleet_schema_version).
#pragma once

#include <vector>

#include "pg_connection.hpp"
#include "scadas/core/status.hpp"

namespace scadas {

inline constexpr int kFleetSchemaVersion = 3;

// The group roles the schema creates (version 2) and who logs in through
// each: `scadas fleet init` prints a login for each kind.
struct FleetRoleGroup {
  const char* kind;  // "car", "driver", "operator"
  const char* role;
  const char* what;  // for the operator, one line
};
inline constexpr FleetRoleGroup kFleetRoleGroups[] = {
    {"car", "scadas_fleet_writer",
     "a car: appends its own vehicles' rows through fleet_append and reads none"},
    {"driver", "scadas_fleet_driver",
     "a driver: reads only the rows of the driver fleet_drivers maps the login to"},
    {"operator", "scadas_fleet_operator",
     "an operator: reads every row (scadas fleet stats, scadas fleet audit)"},
};

// The SQL that takes version i to i + 1, at index i (version 0 is empty).
const std::vector<const char*>& FleetMigrations();

// Version 3's step (fleet_schema_v3_sql.cpp): logins bound to their vehicles.
const char* FleetSchemaV3Sql();

// The database's version; 0 when it has no fleet schema.
Result<int> FleetSchemaVersion(PgConnection& conn);

// Ok when the database holds the tables the operator's tools read (version
// 2 or later); else kFailedPrecondition saying to run `scadas fleet init`.
Status RequireOperatorSchema(PgConnection& conn, int* version = nullptr);

// Migrates to `target` (kFleetSchemaVersion unless a test wants an older
// one). kFailedPrecondition when the database is newer than this build, or
// when this login may not migrate it (a car's: the message says the owner
// runs `scadas fleet init`).
Status MigrateFleetSchema(PgConnection& conn, int target = kFleetSchemaVersion);

}  // namespace scadas
