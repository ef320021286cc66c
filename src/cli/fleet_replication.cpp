// The car's side of --fleet: FleetReplication around the memory's outbox.
#include <iostream>

#include "cli_common.hpp"
#include "scadas/fleet/fleet_url.hpp"
#include "scadas/memory/memory_outbox.hpp"

namespace scadas::cli {

FleetReplication::FleetReplication(std::unique_ptr<FleetReplicator> replicator)
    : replicator_(std::move(replicator)) {
  if (replicator_) replicator_->Start();
}
FleetReplication::FleetReplication(FleetReplication&&) noexcept = default;
FleetReplication& FleetReplication::operator=(FleetReplication&&) noexcept = default;

FleetReplication::~FleetReplication() {
  if (!replicator_) return;
  replicator_->Stop();
  const ReplicationProgress p = replicator_->Progress();
  // Said only when something is left, so a clean exit stays quiet; the rows
  // are safe in the outbox and go with the next run that reaches the fleet.
  if (p.lag_rows > 0) {
    // libpq's errors run to a second line of hints; the first says what failed.
    const std::string error = p.last_error.substr(0, p.last_error.find('\n'));
    std::cerr << "scadas: fleet: " << p.lag_rows << " rows wait in this car's outbox for the "
              << "next connection" << (error.empty() ? "" : "; last error: " + error) << "\n";
  }
}

Result<FleetReplication> StartFleetReplication(const GlobalOptions& g, const SceneMemory* memory,
                                               const std::string& path) {
  std::optional<std::string> url = FleetUrlFrom(g.fleet_url);
  if (!url || memory == nullptr) return FleetReplication();
  Result<std::unique_ptr<MemoryOutbox>> outbox = MemoryOutbox::Open(path);
  if (!outbox.ok()) return outbox.status();
  FleetReplicatorOptions options;
  options.url = *url;
  Result<std::unique_ptr<FleetReplicator>> replicator =
      FleetReplicator::Create(std::move(*outbox), std::move(options));
  if (!replicator.ok()) return replicator.status();
  return FleetReplication(std::move(*replicator));
}

}  // namespace scadas::cli
