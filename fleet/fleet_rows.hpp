// Outbox rows as the fleet's columns, and the fleet's summaries as the car's.
//
// An outbox payload is parsed (nlohmann-json) into the columns of its kind's
// table, each checked for its type: a field missing or of the wrong type
// becomes NULL, and a payload that is not JSON at all still lands (keys and
// driver only), so one bad row never blocks the rows after it.
#pragma once

#include <string>
#include <vector>

#include "pg_connection.hpp"
#include "scadas/memory/memory_outbox.hpp"

namespace scadas {

struct FleetBatch {
  std::string kind;  // ToString(OutboxKind), as fleet_append names it
  std::string rows;  // a JSON array of column objects, for fleet_append
  int count = 0;
};

// `rows` grouped by kind, in the order kinds first appear.
std::vector<FleetBatch> FleetBatches(const std::vector<OutboxRow>& rows);

// Appends the batches in one transaction; the rows the fleet did not have.
// Any error leaves the connection to be dropped (the transaction rolls back).
// kFailedPrecondition when the fleet refuses this login the rows (a vehicle
// another login holds): sending them again will not help until an operator
// acts.
Result<long long> AppendBatches(PgConnection& conn, const std::vector<FleetBatch>& batches,
                                std::chrono::milliseconds timeout);

// fleet_place_summaries(edges, k).
Result<std::vector<FleetPlaceSummary>> PullPlaceSummaries(PgConnection& conn,
                                                          const std::vector<std::string>& edges,
                                                          int k);

// A text[] literal: {"a","b \"c\""}.
std::string PgTextArray(const std::vector<std::string>& items);

}  // namespace scadas
