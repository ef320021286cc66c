// InMemorySource: a car's outbox as a vector of rows (same contract as
// MemoryOutbox: seq from 1, in order, the acknowledged seq per target, the
// stored fleet summaries), for the tests and `scadas fleet bench`'s synthetic
// cars. Thread-safe: a writer appends while the replicator reads.
#pragma once

#include <chrono>
#include <map>
#include <mutex>
#include <string>
#include <vector>

#include "scadas/memory/memory_outbox.hpp"

namespace scadas {

class InMemorySource : public MemoryOutbox {
 public:
  InMemorySource(std::string vehicle, std::vector<std::string> edges = {})
      : vehicle_(std::move(vehicle)), edges_(std::move(edges)) {}

  // Appends a row (its seq is the next one); returns the seq.
  long long Append(OutboxKind kind, const std::string& driver, const std::string& payload);
  // A scene, a recommendation (30 mph) and a decision (accepted, or
  // modified to `final_mph`) at `edge`, bucket 2, in fog by day, as a turn
  // writes them.
  void AppendTurn(const std::string& driver, const std::string& edge, double final_mph,
                  double recommended_mph = 30);
  std::vector<OutboxRow> Rows() const;
  // When row `seq` was appended (steady clock), for lag measurements.
  std::chrono::steady_clock::time_point AppendedAt(long long seq) const;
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
  std::vector<std::chrono::steady_clock::time_point> appended_;
  std::map<std::string, long long> marks_;
  std::vector<FleetPlaceSummary> summaries_;
};

}  // namespace scadas
