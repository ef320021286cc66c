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

// The SQL that takes version i to i + 1, at index i (version 0 is empty).
const std::vector<const char*>& FleetMigrations();

// Version 3's step (fleet_schema_v3_sql.cpp): logins bound to their vehicles.
const char* FleetSchemaV3Sql();

// The database's version; 0 when it has no fleet schema.
Result<int> FleetSchemaVersion(PgConnection& conn);

// Migrates to `target` (kFleetSchemaVersion unless a test wants an older
// one). kFailedPrecondition when the database is newer than this build.
Status MigrateFleetSchema(PgConnection& conn, int target = kFleetSchemaVersion);

}  // namespace scadas
