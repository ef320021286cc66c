#include "scadas/fleet/in_memory_source.hpp"

#include <algorithm>
#include <nlohmann/json.hpp>

namespace scadas {

long long InMemorySource::Append(OutboxKind kind, const std::string& driver,
                                 const std::string& payload) {
  std::lock_guard<std::mutex> lock(mu_);
  OutboxRow row;
  row.seq = static_cast<long long>(rows_.size()) + 1;
  row.kind = kind;
  row.local_id = row.seq;
  row.vehicle = vehicle_;
  row.driver = driver;
  row.payload = payload;
  rows_.push_back(row);
  appended_.push_back(std::chrono::steady_clock::now());
  return row.seq;
}

void InMemorySource::AppendTurn(const std::string& driver, const std::string& edge,
                                double final_mph, double recommended_mph) {
  nlohmann::json place = {{"driver", driver},
                          {"vehicle", vehicle_},
                          {"time", "2026-12-15T10:00:00Z"},
                          {"edge", edge},
                          {"lane", 0},
                          {"pos_m", 130.0},
                          {"pos_bucket", 2},
                          {"road_type", "highway"},
                          {"weather", "fog"},
                          {"visibility_m", 60},
                          {"light", "day"}};
  nlohmann::json scene = place;
  scene["route"] = "r1";
  scene["traffic"] = "light";
  long long scene_id = Append(OutboxKind::kScene, driver, scene.dump());
  nlohmann::json rec = place;
  rec["scene_id"] = scene_id;
  rec["function"] = "set_speed";
  rec["arguments"] = {{"speed", recommended_mph}};
  rec["speed_mph"] = recommended_mph;
  rec["reason"] = "fog";
  long long rec_id = Append(OutboxKind::kRecommendation, driver, rec.dump());
  nlohmann::json dec = place;
  dec["recommendation_id"] = rec_id;
  dec["scene_id"] = scene_id;
  dec["recommended_mph"] = recommended_mph;
  dec["decision"] = final_mph == recommended_mph ? "accepted" : "modified";
  dec["final_mph"] = final_mph;
  Append(OutboxKind::kDecision, driver, dec.dump());
}

std::vector<OutboxRow> InMemorySource::Rows() const {
  std::lock_guard<std::mutex> lock(mu_);
  return rows_;
}

std::chrono::steady_clock::time_point InMemorySource::AppendedAt(long long seq) const {
  std::lock_guard<std::mutex> lock(mu_);
  return appended_.at(static_cast<size_t>(seq - 1));
}

std::vector<FleetPlaceSummary> InMemorySource::Summaries() const {
  std::lock_guard<std::mutex> lock(mu_);
  return summaries_;
}

Result<std::vector<OutboxRow>> InMemorySource::Read(long long after_seq, int limit) {
  std::lock_guard<std::mutex> lock(mu_);
  std::vector<OutboxRow> out;
  for (size_t i = static_cast<size_t>(std::max(0LL, after_seq));
       i < rows_.size() && static_cast<int>(out.size()) < limit; ++i) {
    out.push_back(rows_[i]);
  }
  return out;
}

Result<long long> InMemorySource::ReplicatedThrough(const std::string& target) {
  std::lock_guard<std::mutex> lock(mu_);
  auto it = marks_.find(target);
  return it == marks_.end() ? 0 : it->second;
}

Status InMemorySource::MarkReplicated(const std::string& target, long long seq) {
  std::lock_guard<std::mutex> lock(mu_);
  marks_[target] = seq;
  return Status::Ok();
}

Result<long long> InMemorySource::LastSeq() {
  std::lock_guard<std::mutex> lock(mu_);
  return static_cast<long long>(rows_.size());
}

Result<std::vector<std::string>> InMemorySource::KnownEdges(int limit) {
  std::lock_guard<std::mutex> lock(mu_);
  std::vector<std::string> out(edges_.begin(),
                               edges_.begin() + std::min<size_t>(edges_.size(), limit));
  return out;
}

Status InMemorySource::StoreFleetSummaries(const std::vector<std::string>& /*edges*/,
                                           const std::vector<FleetPlaceSummary>& summaries) {
  std::lock_guard<std::mutex> lock(mu_);
  summaries_ = summaries;
  return Status::Ok();
}

}  // namespace scadas
