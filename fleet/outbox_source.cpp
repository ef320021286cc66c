// The car's MemoryOutbox as the replicator's source: a thin adapter, so the
// replicator depends on an interface tests can fill from a vector.
#include "scadas/fleet/fleet_replicator.hpp"

namespace scadas {
namespace {

class OutboxSource : public ReplicationSource {
 public:
  explicit OutboxSource(std::unique_ptr<MemoryOutbox> outbox) : outbox_(std::move(outbox)) {}
  Result<std::vector<OutboxRow>> Read(long long after_seq, int limit) override {
    return outbox_->Read(after_seq, limit);
  }
  Result<long long> ReplicatedThrough(const std::string& target) override {
    return outbox_->ReplicatedThrough(target);
  }
  Status MarkReplicated(const std::string& target, long long seq) override {
    return outbox_->MarkReplicated(target, seq);
  }
  Result<long long> LastSeq() override { return outbox_->LastSeq(); }
  Result<std::vector<std::string>> KnownEdges(int limit) override {
    return outbox_->KnownEdges(limit);
  }
  Status StoreFleetSummaries(const std::vector<std::string>& edges,
                             const std::vector<FleetPlaceSummary>& summaries) override {
    return outbox_->StoreFleetSummaries(edges, summaries);
  }

 private:
  std::unique_ptr<MemoryOutbox> outbox_;
};

}  // namespace

std::unique_ptr<ReplicationSource> OutboxReplicationSource(std::unique_ptr<MemoryOutbox> outbox) {
  return std::make_unique<OutboxSource>(std::move(outbox));
}

}  // namespace scadas
