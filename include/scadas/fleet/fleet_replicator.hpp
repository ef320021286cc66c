// FleetReplicator: drains a car's outbox into the fleet database, in the
// background, and pulls the fleet's knowledge of the car's places back down.
//
// The car stays offline-first: the replicator's thread alone talks to the
// network, and Start(), Stop(), Notify() and Progress() never wait on it
// (Stop() waits at most its flush deadline). Each batch is read after what
// the fleet has acknowledged, appended in one PostgreSQL transaction with
// INSERT ... ON CONFLICT (vehicle, seq) DO NOTHING, committed, and only then
// marked replicated in the outbox: a crash or a cut link anywhere re-sends
// rows the fleet ignores, so nothing is lost and nothing is doubled. On any
// error it backs off (bounded exponential), reconnects and resumes. A batch
// the fleet refuses (this login may not write the rows' vehicle, fleet
// schema 3) stays in the outbox, unacknowledged: it is logged once as an
// error that will not pass by itself, and retried at max_backoff, so an
// operator's fix needs no restart.
#pragma once

#include <chrono>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "scadas/core/status.hpp"
#include "scadas/memory/memory_outbox.hpp"

namespace scadas {

struct FleetReplicatorOptions {
  std::string url;  // --fleet / SCADAS_FLEET_URL
  // The password when not in the URL; unset: $SCADAS_FLEET_PASSWORD_FILE,
  // else libpq's own PGPASSWORD / PGPASSFILE.
  std::optional<std::string> password;
  int batch_rows = 500;
  std::chrono::milliseconds min_backoff{200};
  std::chrono::milliseconds max_backoff{5000};
  std::chrono::milliseconds idle_poll{200};  // how often an idle outbox is read
  std::chrono::milliseconds connect_timeout{5000};
  std::chrono::milliseconds query_timeout{5000};
  std::chrono::milliseconds stop_deadline{2000};  // Stop()'s flush budget
  std::chrono::milliseconds summary_interval{30000};
  int summary_k = 5;     // the fleet floors it at its own minimum
  int route_edges = 64;  // KnownEdges(limit) for the summaries
  bool migrate = true;   // bring the fleet schema up to date on connect
};

struct ReplicationProgress {
  long long acked_seq = 0;  // the fleet has every row through this seq
  long long last_seq = 0;   // the outbox's newest row
  long long lag_rows = 0;   // last_seq - acked_seq
  bool connected = false;
  std::string last_error;    // the latest failure, URL and password redacted; "" if none
  long long rows_sent = 0;   // rows committed by this replicator (re-sends included)
  long long rows_added = 0;  // of those, rows the fleet did not have
  int connects = 0;          // successful connections (1 + reconnects)
  int summary_pulls = 0;     // successful fleet_place_summaries pulls
};

class FleetReplicator {
 public:
  // kInvalidArgument without a URL; the password file's errors (a file
  // others may read is refused). Does not connect: Start() does, later.
  static Result<std::unique_ptr<FleetReplicator>> Create(std::unique_ptr<MemoryOutbox> source,
                                                         FleetReplicatorOptions options);
  FleetReplicator(const FleetReplicator&) = delete;
  FleetReplicator& operator=(const FleetReplicator&) = delete;
  ~FleetReplicator();  // Stop()

  void Start();  // starts the thread (once)
  // Flushes what it can within stop_deadline, then ends the thread.
  void Stop();
  // Wakes the thread now (e.g. after the car stored a row) instead of at
  // the next idle poll.
  void Notify();
  ReplicationProgress Progress() const;

 private:
  struct Impl;
  explicit FleetReplicator(std::unique_ptr<Impl> impl);
  std::unique_ptr<Impl> impl_;
};

}  // namespace scadas
