// The local refiner on the paraphrase corpus: accuracy on the held-out fifth
// and the confusion between actuating and non-actuating intents.
//
// Prints the figures docs/refiner.md quotes. SCADAS_REFINER_MISSES=1 also
// prints the train-split rows it gets wrong (the held-out rows are never
// printed: they are for measuring, not for tuning).
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <sstream>
#include <string>

#include "scadas/backends/local/intent_classifier.hpp"
#include "scadas/backends/local/local_modules.hpp"
#include "scadas/backends/local/paraphrase_corpus.hpp"
#include "scadas/core/refiner.hpp"

namespace scadas {
namespace {

std::vector<Paraphrase> LoadCommitted(const char* name = "paraphrases.tsv") {
  std::ifstream in(std::string(SCADAS_SOURCE_DIR) + "/data/refiner/" + name);
  std::stringstream ss;
  ss << in.rdbuf();
  auto rows = ParseParaphrases(ss.str());
  EXPECT_TRUE(rows.ok()) << rows.status().message();
  return rows.ok() ? *rows : std::vector<Paraphrase>{};
}

std::vector<Paraphrase> Split(const std::vector<Paraphrase>& all, bool heldout) {
  std::vector<Paraphrase> out;
  for (const auto& p : all) {
    if (p.heldout == heldout) out.push_back(p);
  }
  return out;
}

void Print(const char* title, const RefinerScore& s) {
  std::printf("%s: %d/%d = %.1f%%\n", title, s.correct, s.rows, 100 * s.accuracy());
  for (const auto& [intent, n] : s.per_intent_rows) {
    int ok = s.per_intent_correct.count(intent) ? s.per_intent_correct.at(intent) : 0;
    std::printf("  %-24s %3d/%3d\n", intent.c_str(), ok, n);
  }
  std::printf("  gold \\ got        actuating  answered  asked\n");
  std::printf("  non-actuating     %9d %9d %6d\n", s.confusion[0][0], s.confusion[0][1],
              s.confusion[0][2]);
  std::printf("  actuating         %9d %9d %6d\n", s.confusion[1][0], s.confusion[1][1],
              s.confusion[1][2]);
  std::printf("  actuating with the wrong function or value: %d\n", s.wrong_actuation);
  if (std::getenv("SCADAS_REFINER_MISSES")) {
    for (const auto& m : s.misses) std::printf("  MISS %s\n", m.c_str());
  }
}

TEST(ParaphraseCorpus, HasAThousandRowsAndAHashedHeldOutFifth) {
  auto all = LoadCommitted();
  ASSERT_GE(all.size(), 1000u);
  const double share = static_cast<double>(Split(all, true).size()) / all.size();
  EXPECT_GT(share, 0.15);
  EXPECT_LT(share, 0.25);
  // The binary's copy is the committed file: the classifier trains on what is reviewed.
  EXPECT_EQ(EmbeddedParaphrases().size(), all.size());
}

TEST(ParaphraseCorpus, RejectsASplitThatDisagreesWithTheHash) {
  const std::string line = "set speed to 40\t-\tset_speed\t{\"speed\": 40}\t";
  const bool heldout = IsHeldOut("set speed to 40");
  EXPECT_TRUE(ParseParaphrases(line + (heldout ? "heldout" : "train")).ok());
  EXPECT_FALSE(ParseParaphrases(line + (heldout ? "train" : "heldout")).ok());
}

TEST(RefinerCorpus, HeldOutAccuracyAndCostlyConfusion) {
  auto all = LoadCommitted();
  auto refiner = MakeLocalRefiner();
  RefinerScore train = ScoreRefiner(*refiner, Split(all, false), /*keep_misses=*/true);
  RefinerScore held = ScoreRefiner(*refiner, Split(all, true), /*keep_misses=*/false);
  Print("train split", train);
  Print("held-out fifth", held);
  EXPECT_GE(held.accuracy(), 0.90);
  // A question or a chat line turned into a change to the car is the costly error.
  EXPECT_LE(held.confusion[0][0], 2);
}

// Paraphrases written by hand outside the generator's templates: the held-out
// fifth shares templates with the train rows, this set does not.
TEST(RefinerCorpus, HandWrittenParaphrasesOutsideTheTemplates) {
  auto fresh = LoadCommitted("fresh_paraphrases.tsv");
  ASSERT_GE(fresh.size(), 100u);
  auto refiner = MakeLocalRefiner();
  RefinerScore score = ScoreRefiner(*refiner, fresh, /*keep_misses=*/false);
  Print("hand-written, outside the templates", score);
  EXPECT_GE(score.accuracy(), 0.80);
  EXPECT_LE(score.confusion[0][0], 2);
}

// Trained on four fifths of the train split, scored on the fifth left: what
// the thresholds in intent_classifier.cpp were chosen on (never the held-out rows).
TEST(IntentClassifier, ConfidentGuessesAreRightOnUnseenTrainRows) {
  auto train = Split(LoadCommitted(), false);
  int confident = 0, confident_right = 0, right = 0, fills = 0, fills_right = 0;
  for (uint32_t fold = 0; fold < 4; ++fold) {
    std::vector<Paraphrase> fit, check;
    for (const auto& p : train) ((Fnv1a32(p.utterance) / 5) % 4 == fold ? check : fit).push_back(p);
    IntentClassifier c = IntentClassifier::Train(fit);
    for (const auto& p : check) {
      IntentGuess g = c.Classify(p.utterance, p.pending);
      right += g.intent == p.intent;
      if (g.Confident()) {
        ++confident;
        confident_right += g.intent == p.intent;
      }
      if (g.FillsIn()) {
        ++fills;
        fills_right += g.intent == p.intent;
      }
    }
  }
  std::printf(
      "classifier, 4-fold on train: %.1f%% right, %.1f%% confident, %.1f%% of those right\n",
      100.0 * right / train.size(), 100.0 * confident / train.size(),
      100.0 * confident_right / std::max(confident, 1));
  std::printf("  fill-in threshold: %.1f%% covered, %.1f%% of those right\n",
              100.0 * fills / train.size(), 100.0 * fills_right / std::max(fills, 1));
  EXPECT_GE(static_cast<double>(confident_right) / std::max(confident, 1), 0.95);
  EXPECT_GE(static_cast<double>(fills_right) / std::max(fills, 1), 0.95);
  EXPECT_GE(static_cast<double>(confident) / train.size(), 0.5);
}

TEST(IntentClassifier, HeldOutFifthAlone) {
  auto held = Split(LoadCommitted(), true);
  int right = 0;
  for (const auto& p : held) {
    right += IntentClassifier::Default().Classify(p.utterance, p.pending).intent == p.intent;
  }
  std::printf("classifier alone on the held-out fifth: %d/%zu = %.1f%%\n", right, held.size(),
              100.0 * right / held.size());
  EXPECT_GE(static_cast<double>(right) / held.size(), 0.8);
}

}  // namespace
}  // namespace scadas
