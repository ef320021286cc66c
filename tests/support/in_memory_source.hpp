// InMemorySource: a car's outbox as a vector of rows, for the replicator's
// tests until MemoryOutbox lands (same contract: seq from 1, in order, the
// acknowledged seq per target, the stored fleet summaries). Thread-safe: the
// test appends while the replicator reads.
#pragma once

#include <map>
#include <mutex>
#include <string>
#include <vector>

#include "scadas/fleet/fleet_replicator.hpp"

namespace scadas::testing {

class InMemorySource : public ReplicationSource {
 public:
  InMemorySource(std::string vehicle, std::vector<std::string> edges = {})
      : vehicle_(std::move(vehicle)), edges_(std::move(edges)) {}

  // Appends a row (its seq is the next one); returns the seq.
  long long Append(OutboxKind kind, const std::string& driver, const std::string& payload);
  // A scene, a recommendation and a decision at `edge`, as a turn writes them.
  void AppendTurn(const std::string& driver, const std::string& edge, double final_mph);
  std::vector<OutboxRow> Rows() const;
  std::vector<FleetPlaceSummary> Summaries() const;

  Result<std::vector<OutboxRow>> Read(long long after_seq, int limit) override;
  Result<long long> ReplicatedThrough(const std::string& target) override;
  Status MarkReplicated(const std::string& target, long long seq) override;
  Result<long long> LastSeq() override;
  Result<std::vector<std::string>> KnownEdges(int limit) override;
  Status StoreFleetSummaries(const std::vector<std::string>& edges,
                             const std::vector<FleetPlaceSummary>& summaries) override;

 private:
  mutable std::mutex mu_;
  std::string vehicle_;
  std::vector<std::string> edges_;
  std::vector<OutboxRow> rows_;
  std::map<std::string, long long> marks_;
  std::vector<FleetPlaceSummary> summaries_;
};

}  // namespace scadas::testing
