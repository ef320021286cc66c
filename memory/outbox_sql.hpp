// The outbox rows' SQL, private to memory/: one INSERT ... SELECT per kind
// that builds the payload (memory_outbox.hpp lists its fields) with SQLite's
// json_object from the stored row. Both the v5 migration (which backfills
// every existing row) and the Record* calls (one row, in the transaction
// that stores it) use these, so the two can never disagree on a payload.
#pragma once

#include <string>

#include "scadas/memory/memory_outbox.hpp"

namespace scadas::memory {

// INSERT INTO outbox ... SELECT ... for the rows of `kind`'s table matching
// `where` (an SQL condition on the table's alias: s scenes, r
// recommendations, c confirmations, m commands), in id order. A command
// without a recommendation has no scene to take its driver and vehicle
// from: they are `driver_sql` and `vehicle_sql` (SQL expressions).
std::string OutboxInsertSql(OutboxKind kind, const std::string& where,
                            const std::string& driver_sql, const std::string& vehicle_sql);

}  // namespace scadas::memory
