// The refiner's paraphrase corpus (data/refiner/paraphrases.tsv) and the
// score of a refiner on it.
//
// One row per spoken request: what was heard, which function awaited a
// decision, the intent and the slots a driver meant. A fixed fifth of the
// rows (FNV-1a hash of the utterance % 5 == 0) is held out: never used to
// tune the grammar nor to train the intent classifier, only to measure.
#pragma once

#include <cstdint>
#include <map>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "scadas/core/refiner.hpp"
#include "scadas/core/status.hpp"

namespace scadas {

struct Paraphrase {
  std::string utterance;
  std::optional<std::string> pending;  // function awaiting a decision
  Intent intent = Intent::kUnknown;
  Slots slots;  // only speed, delta, gap, gap_delta and enabled are filled
  bool heldout = false;
};

// FNV-1a, 32 bits: the split's hash, the same in the generator script.
uint32_t Fnv1a32(std::string_view s);
bool IsHeldOut(std::string_view utterance);

// Parse the TSV (utterance, pending or "-", intent, slots JSON, split); lines
// starting with '#' are comments. A row whose split column disagrees with the
// hash is an error: the held-out fifth cannot drift by hand edits. The split
// "fresh" marks hand-written rows outside the corpus, measured only.
Result<std::vector<Paraphrase>> ParseParaphrases(std::string_view tsv);

// The corpus as built into the binary (the classifier trains on its train rows).
const std::vector<Paraphrase>& EmbeddedParaphrases();

// Intents whose acceptance changes the car: the costly ones to get wrong.
bool IsActuating(Intent i);

struct RefinerScore {
  int rows = 0;
  int correct = 0;  // intent and every gold slot right
  // Costly-error confusion: gold actuating or not, against what came back:
  // an actuating intent, a non-actuating answer, or a question (unknown).
  // Index [gold_actuating][0 actuating, 1 non-actuating, 2 asked].
  int confusion[2][3] = {{0, 0, 0}, {0, 0, 0}};
  int wrong_actuation = 0;  // gold actuating, a different actuation or value came back
  std::map<std::string, int> per_intent_rows, per_intent_correct;
  std::vector<std::string> misses;  // "utterance | gold -> got", for the train split only
  double accuracy() const { return rows ? static_cast<double>(correct) / rows : 0; }
};

// Whether a refined query gets the row right: same intent, and each slot the
// row names equal (speeds within 0.6 mph, so km/h conversion rounding passes).
bool Matches(const Paraphrase& gold, const Metadata& got);

RefinerScore ScoreRefiner(Refiner& refiner, const std::vector<Paraphrase>& rows, bool keep_misses);

}  // namespace scadas
