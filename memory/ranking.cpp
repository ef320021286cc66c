#include "ranking.hpp"

#include <algorithm>
#include <cmath>

#include "scadas/memory/scene_memory.hpp"

namespace scadas::memory {

std::vector<MemoryHit> RankRecall(const RecallQuery& query, std::vector<RecallCandidate> candidates,
                                  int k) {
  // By id first, so that near-ties (within 1e-9) come out the same whatever
  // order the rows were read in.
  std::stable_sort(candidates.begin(), candidates.end(),
                   [](const RecallCandidate& a, const RecallCandidate& b) {
                     return a.hit.scene_id < b.hit.scene_id;
                   });
  std::vector<MemoryHit> hits;
  hits.reserve(candidates.size());
  for (RecallCandidate& c : candidates) {
    MemoryHit h = std::move(c.hit);
    h.similarity = Similarity(query.embedding, c.embedding);
    h.same_place = c.same_place;
    h.same_conditions = SameConditions(h.facts, query.facts);
    if (!hits.empty() && hits.back().scene_id == h.scene_id) {
      hits.back() = std::move(h);  // the last reading of a row wins
    } else {
      hits.push_back(std::move(h));
    }
  }
  std::sort(hits.begin(), hits.end(), [](const MemoryHit& a, const MemoryHit& b) {
    int ra = (a.same_place && a.same_conditions) * 2 + a.same_place;
    int rb = (b.same_place && b.same_conditions) * 2 + b.same_place;
    if (ra != rb) return ra > rb;
    if (std::abs(a.similarity - b.similarity) > 1e-9) return a.similarity > b.similarity;
    return a.scene_id > b.scene_id;
  });
  if (k < 0) k = 0;
  if (static_cast<int>(hits.size()) > k) hits.resize(static_cast<size_t>(k));
  return hits;
}

void SortByLikeness(std::vector<std::pair<double, long long>>* scored) {
  std::sort(scored->begin(), scored->end(), [](const auto& a, const auto& b) {
    if (a.first != b.first) return a.first > b.first;
    return a.second > b.second;
  });
}

}  // namespace scadas::memory
