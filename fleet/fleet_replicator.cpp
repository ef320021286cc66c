#include "scadas/fleet/fleet_replicator.hpp"

#include <spdlog/spdlog.h>

#include <algorithm>
#include <condition_variable>
#include <mutex>
#include <thread>

#include "fleet_connect.hpp"
#include "fleet_rows.hpp"
#include "fleet_schema.hpp"
#include "pg_connection.hpp"
#include "scadas/fleet/fleet_url.hpp"

namespace scadas {
namespace {

using Clock = std::chrono::steady_clock;
using std::chrono::milliseconds;

}  // namespace

struct FleetReplicator::Impl {
  FleetReplicatorOptions options;
  std::unique_ptr<MemoryOutbox> source;
  std::string target;  // the URL without credentials: the outbox's name for this fleet
  std::vector<std::string> secrets;  // passwords, only to scrub messages

  mutable std::mutex mu;
  std::condition_variable wake;
  bool notified = false;
  bool stopping = false;
  Clock::time_point stop_deadline;
  ReplicationProgress progress;
  std::thread thread;

  // The thread's own state.
  std::unique_ptr<PgConnection> conn;
  std::optional<long long> acked;
  Clock::time_point next_pull;
  milliseconds backoff{0};

  bool Stopping() {
    std::lock_guard<std::mutex> lock(mu);
    return stopping;
  }
  // Waits `d`, or less when woken (Notify, Stop); false once stopping.
  void Sleep(milliseconds d) {
    std::unique_lock<std::mutex> lock(mu);
    wake.wait_for(lock, d, [&] { return notified || stopping; });
    notified = false;
  }
  // `usual`, or what is left of Stop()'s deadline when that is less.
  milliseconds Budget(milliseconds usual) {
    std::lock_guard<std::mutex> lock(mu);
    if (!stopping) return usual;
    auto left = std::chrono::duration_cast<milliseconds>(stop_deadline - Clock::now());
    return std::clamp(left, milliseconds(1), usual);
  }
  // Logs the first error of an outage. kFailedPrecondition (the fleet
  // refused the rows, or its schema does not match) will not pass by itself:
  // said once as an error, then retried only at the longest backoff, so an
  // operator's fix is picked up without a restart.
  void RecordError(const Status& s) {
    std::string msg = s.ToString();
    for (const std::string& secret : secrets) msg = ScrubSecret(std::move(msg), secret);
    const bool refused = s.code() == Status::Code::kFailedPrecondition;
    bool first;
    {
      std::lock_guard<std::mutex> lock(mu);
      first =
          refused ? progress.last_error != msg : progress.last_error.empty() || progress.connected;
      progress.last_error = msg;
      progress.connected = conn != nullptr && conn->healthy();
    }
    if (refused) backoff = options.max_backoff;
    if (!first) return;
    if (refused) {
      spdlog::error(
          "fleet: {}; this will not pass by itself: the rows stay in this car's outbox, "
          "unacknowledged, until it is fixed (docs/fleet.md)",
          msg);
    } else {
      spdlog::warn("fleet: {} (retrying in the background)", msg);
    }
  }
  void BackOff() {
    backoff =
        std::min(options.max_backoff, backoff.count() == 0 ? options.min_backoff : backoff * 2);
    Sleep(backoff);
  }

  Status Connect() {
    PgConnectOptions o;
    o.url = options.url;
    o.password = options.password;
    o.connect_timeout = Budget(options.connect_timeout);
    o.query_timeout = Budget(options.query_timeout);
    o.application_name = "scadas-replicator";
    Result<std::unique_ptr<PgConnection>> c = PgConnection::Connect(o);
    if (!c.ok()) return c.status();
    Status schema = options.migrate ? MigrateFleetSchema(**c) : Status::Ok();
    if (schema.ok()) {
      Result<int> v = FleetSchemaVersion(**c);
      if (!v.ok()) return v.status();
      if (*v != kFleetSchemaVersion) {
        return Status::FailedPrecondition("the fleet database is at schema version " +
                                          std::to_string(*v) + ", this scadas needs " +
                                          std::to_string(kFleetSchemaVersion));
      }
    }
    if (!schema.ok()) return schema;
    conn = std::move(*c);
    next_pull = Clock::now();  // the fleet's knowledge, first thing
    std::lock_guard<std::mutex> lock(mu);
    progress.connected = true;
    ++progress.connects;
    if (progress.connects > 1) spdlog::info("fleet: reconnected to {}", RedactUrl(options.url));
    return Status::Ok();
  }

  // How far the fleet has the outbox, and how much waits: read from the
  // car's file, so Progress() tells the truth offline too.
  Status ReadOutboxState() {
    if (!acked) {
      Result<long long> through = source->ReplicatedThrough(target);
      if (!through.ok()) return through.status();
      acked = *through;
    }
    Result<long long> last = source->LastSeq();
    if (!last.ok()) return last.status();
    std::lock_guard<std::mutex> lock(mu);
    progress.acked_seq = *acked;
    progress.last_seq = *last;
    progress.lag_rows = std::max(0LL, *last - *acked);
    return Status::Ok();
  }

  // One batch; *sent is false when the outbox had nothing new.
  Status ReplicateBatch(bool* sent) {
    *sent = false;
    if (Status s = ReadOutboxState(); !s.ok()) return s;
    Result<std::vector<OutboxRow>> rows = source->Read(*acked, options.batch_rows);
    if (!rows.ok()) return rows.status();
    if (rows->empty()) return Status::Ok();
    Result<long long> added =
        AppendBatches(*conn, FleetBatches(*rows), Budget(options.query_timeout));
    if (!added.ok()) {
      conn.reset();  // whatever failed, the transaction is gone with the link
      return added.status();
    }
    // Committed: a crash from here re-sends rows the fleet ignores.
    long long through = rows->back().seq;
    if (Status s = source->MarkReplicated(target, through); !s.ok()) return s;
    acked = through;
    *sent = true;
    std::lock_guard<std::mutex> lock(mu);
    progress.acked_seq = through;
    progress.lag_rows = std::max(0LL, progress.last_seq - through);
    progress.rows_sent += static_cast<long long>(rows->size());
    progress.rows_added += *added;
    return Status::Ok();
  }

  Status PullSummaries() {
    next_pull = Clock::now() + options.summary_interval;
    Result<std::vector<std::string>> edges = source->KnownEdges(options.route_edges);
    if (!edges.ok()) return edges.status();
    if (edges->empty()) return Status::Ok();
    Result<std::vector<FleetPlaceSummary>> summaries =
        PullPlaceSummaries(*conn, *edges, options.summary_k);
    if (!summaries.ok()) {
      if (!conn->healthy()) conn.reset();
      return summaries.status();
    }
    if (Status s = source->StoreFleetSummaries(*edges, *summaries); !s.ok()) return s;
    std::lock_guard<std::mutex> lock(mu);
    ++progress.summary_pulls;
    return Status::Ok();
  }

  void Run() {
    for (;;) {
      bool stop = Stopping();
      if (stop && Clock::now() >= stop_deadline) break;
      if (conn == nullptr) {
        if (Status s = ReadOutboxState(); !s.ok()) RecordError(s);
        if (Status s = Connect(); !s.ok()) {
          RecordError(s);
          if (stop) break;  // one try for the flush, within its budget
          BackOff();
          continue;
        }
      }
      bool sent = false;
      Status s = ReplicateBatch(&sent);
      if (s.ok() && !sent && !stop && Clock::now() >= next_pull) s = PullSummaries();
      if (!s.ok()) {
        RecordError(s);
        if (stop) break;
        BackOff();
        continue;
      }
      backoff = milliseconds(0);
      if (!sent) {
        if (stop) break;  // flushed
        Sleep(options.idle_poll);
      }
    }
    conn.reset();
    std::lock_guard<std::mutex> lock(mu);
    progress.connected = false;
  }
};

Result<std::unique_ptr<FleetReplicator>> FleetReplicator::Create(
    std::unique_ptr<MemoryOutbox> source, FleetReplicatorOptions options) {
  if (source == nullptr) return Status::InvalidArgument("no replication source");
  Result<PgConnectOptions> connect = FleetConnectOptions(options.url, options.password);
  if (!connect.ok()) return connect.status();
  options.password = connect->password;
  auto impl = std::make_unique<Impl>();
  impl->secrets = {PasswordInUrl(options.url), options.password.value_or("")};
  impl->target = FleetTarget(options.url);
  impl->options = std::move(options);
  impl->source = std::move(source);
  return std::unique_ptr<FleetReplicator>(new FleetReplicator(std::move(impl)));
}

FleetReplicator::FleetReplicator(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}
FleetReplicator::~FleetReplicator() { Stop(); }

void FleetReplicator::Start() {
  if (impl_->thread.joinable()) return;
  impl_->thread = std::thread([this] { impl_->Run(); });
}

void FleetReplicator::Stop() {
  {
    std::lock_guard<std::mutex> lock(impl_->mu);
    if (!impl_->stopping) {
      impl_->stopping = true;
      impl_->stop_deadline = Clock::now() + impl_->options.stop_deadline;
    }
  }
  impl_->wake.notify_all();
  if (impl_->thread.joinable()) impl_->thread.join();
}

void FleetReplicator::Notify() {
  {
    std::lock_guard<std::mutex> lock(impl_->mu);
    impl_->notified = true;
  }
  impl_->wake.notify_all();
}

ReplicationProgress FleetReplicator::Progress() const {
  std::lock_guard<std::mutex> lock(impl_->mu);
  return impl_->progress;
}

}  // namespace scadas
