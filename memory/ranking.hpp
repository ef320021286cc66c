// How Recall orders what it found, private to memory/: pure functions of the
// candidate rows and the query, with no SQLite or faiss behind them, so the
// ranking is pinned on its own (tests/memory_ranking_test.cpp).
#pragma once

#include <utility>
#include <vector>

#include "scadas/core/responder.hpp"
#include "scadas/core/scene.hpp"

namespace scadas::memory {

// What the turn is looking for.
struct RecallQuery {
  std::vector<float> embedding;  // memory::Combine of the turn's facts and frame descriptor
  SceneFacts facts;
};

// A stored scene Recall may answer with, as read from its row.
struct RecallCandidate {
  // scene_id, when, edge, pos_m and facts as stored; the rest is filled in
  // by RankRecall (similarity, same_place, same_conditions) or by the caller
  // afterwards (what was recommended and decided there).
  MemoryHit hit;
  std::vector<float> embedding;  // of this embedding version
  bool same_place = false;       // on the map anchor (same edge, within kSamePlaceRadiusM)
};

// The best k of `candidates` for `query`, best first: same place and same
// conditions, then same place, then the rest; within each, the more similar
// embedding first (cosine, equal within 1e-9), then the newer scene (higher
// id). A scene id given twice counts once.
std::vector<MemoryHit> RankRecall(const RecallQuery& query, std::vector<RecallCandidate> candidates,
                                  int k);

// Orders (similarity, scene id) pairs from the index best first, the newer
// scene first among equals: the order in which Recall reads rows of scenes
// not at this place, until it has k.
void SortByLikeness(std::vector<std::pair<double, long long>>* scored);

}  // namespace scadas::memory
