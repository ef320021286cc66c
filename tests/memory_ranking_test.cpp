// How Recall orders what it found (memory/ranking.hpp), on candidate rows
// made up here: no database, no index.
#include <gtest/gtest.h>

#include <algorithm>
#include <optional>
#include <vector>

#include "embedding.hpp"
#include "ranking.hpp"
#include "scadas/memory/scene_memory.hpp"
#include "test_fixtures.hpp"

namespace scadas::memory {
namespace {

using testing::RainScene;

SceneFacts Clear() {
  SceneFacts f = RainScene();
  f.weather = Weather::kClear;
  return f;
}

RecallQuery QueryFor(const SceneFacts& facts) { return {Combine(facts, std::nullopt), facts}; }

// A stored scene with these facts (its embedding is theirs).
RecallCandidate Row(long long id, const SceneFacts& facts, bool same_place) {
  RecallCandidate c;
  c.hit.scene_id = id;
  c.hit.facts = facts;
  c.embedding = Combine(facts, std::nullopt);
  c.same_place = same_place;
  return c;
}

std::vector<long long> Ids(const std::vector<MemoryHit>& hits) {
  std::vector<long long> ids;
  for (const MemoryHit& h : hits) ids.push_back(h.scene_id);
  return ids;
}

TEST(RecallRanking, SamePlaceAndConditionsFirstThenSamePlaceThenLikeness) {
  const std::vector<RecallCandidate> rows = {
      Row(1, RainScene(), false),  // most like the query, elsewhere
      Row(2, Clear(), true),       // here, other weather
      Row(3, RainScene(), true),   // here, same conditions
  };
  std::vector<MemoryHit> hits = RankRecall(QueryFor(RainScene()), rows, 10);
  EXPECT_EQ(Ids(hits), (std::vector<long long>{3, 2, 1}));
  EXPECT_TRUE(hits[0].same_place && hits[0].same_conditions);
  EXPECT_TRUE(hits[1].same_place && !hits[1].same_conditions);
  EXPECT_FALSE(hits[2].same_place);
  EXPECT_NEAR(hits[0].similarity, 1.0, 1e-6);
  EXPECT_LT(hits[1].similarity, hits[2].similarity);
}

TEST(RecallRanking, WithinATierTheMoreSimilarFirstAndTheNewerAmongEquals) {
  const std::vector<RecallCandidate> rows = {Row(4, Clear(), false), Row(5, RainScene(), false),
                                             Row(6, RainScene(), false)};
  EXPECT_EQ(Ids(RankRecall(QueryFor(RainScene()), rows, 10)), (std::vector<long long>{6, 5, 4}));
}

TEST(RecallRanking, TheOrderRowsWereReadInDoesNotMatter) {
  std::vector<RecallCandidate> rows = {Row(1, RainScene(), false), Row(2, Clear(), true),
                                       Row(3, RainScene(), true), Row(4, Clear(), false),
                                       Row(5, RainScene(), false)};
  const std::vector<long long> expected = Ids(RankRecall(QueryFor(RainScene()), rows, 10));
  std::reverse(rows.begin(), rows.end());
  EXPECT_EQ(Ids(RankRecall(QueryFor(RainScene()), rows, 10)), expected);
  std::rotate(rows.begin(), rows.begin() + 2, rows.end());
  EXPECT_EQ(Ids(RankRecall(QueryFor(RainScene()), rows, 10)), expected);
}

TEST(RecallRanking, KeepsTheBestKAndASceneOnce) {
  const std::vector<RecallCandidate> rows = {Row(1, Clear(), false), Row(2, RainScene(), true),
                                             Row(2, RainScene(), true), Row(3, RainScene(), false)};
  EXPECT_EQ(Ids(RankRecall(QueryFor(RainScene()), rows, 2)), (std::vector<long long>{2, 3}));
  EXPECT_EQ(RankRecall(QueryFor(RainScene()), rows, 10).size(), 3u);
  EXPECT_TRUE(RankRecall(QueryFor(RainScene()), rows, 0).empty());
}

TEST(RecallRanking, StoredFieldsPassThrough) {
  RecallCandidate c = Row(9, RainScene(), true);
  c.hit.when = "2026-01-01T00:00:00.000Z";
  c.hit.edge = "e12";
  c.hit.pos_m = 130;
  std::vector<MemoryHit> hits = RankRecall(QueryFor(RainScene()), {c}, 1);
  ASSERT_EQ(hits.size(), 1u);
  EXPECT_EQ(hits[0].when, "2026-01-01T00:00:00.000Z");
  EXPECT_EQ(hits[0].edge, "e12");
  EXPECT_EQ(hits[0].pos_m, 130);
  EXPECT_EQ(hits[0].decision, "");  // decisions are the caller's, read afterwards
}

TEST(RecallRanking, OthersAreReadBestFirstAndNewerAmongEquals) {
  std::vector<std::pair<double, long long>> scored = {{0.5, 1}, {0.9, 2}, {0.9, 3}, {0.7, 4}};
  SortByLikeness(&scored);
  const std::vector<std::pair<double, long long>> expected = {
      {0.9, 3}, {0.9, 2}, {0.7, 4}, {0.5, 1}};
  EXPECT_EQ(scored, expected);
}

}  // namespace
}  // namespace scadas::memory
