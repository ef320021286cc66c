// A second opinion on the driver's intent: a nearest-neighbour classifier
// over the paraphrase corpus.
//
// The grammar knows the phrasings it was written for; the classifier
// generalises by resemblance (character n-grams and words, TF-IDF weighted,
// cosine similarity, the k nearest training rows vote). It is local,
// deterministic and small, and it trains in milliseconds from the corpus
// built into the binary, so there are no weights to keep in step with the
// data: edit data/refiner/paraphrases.tsv (or its generator) and rebuild.
#pragma once

#include <optional>
#include <string>
#include <string_view>
#include <unordered_map>
#include <utility>
#include <vector>

#include "scadas/backends/local/paraphrase_corpus.hpp"
#include "scadas/core/refiner.hpp"

namespace scadas {

struct IntentGuess {
  Intent intent = Intent::kUnknown;
  double confidence = 0;  // share of the neighbours' similarity that voted for intent
  double similarity = 0;  // cosine similarity of the nearest neighbour
  // Confident enough to stand against the grammar or fill in for it.
  bool Confident() const;
  // Confident enough to answer when the grammar found nothing.
  bool FillsIn() const;
};

class IntentClassifier {
 public:
  // Trains on every row given (pass the train split only).
  static IntentClassifier Train(const std::vector<Paraphrase>& rows);
  // Trained on the train split of the embedded corpus, once.
  static const IntentClassifier& Default();

  IntentGuess Classify(std::string_view utterance, const std::optional<std::string>& pending) const;

 private:
  using SparseVector = std::vector<std::pair<int, float>>;  // sorted by feature id
  SparseVector Vectorize(std::string_view utterance,
                         const std::optional<std::string>& pending) const;

  std::unordered_map<std::string, int> vocabulary_;
  std::vector<float> idf_;
  std::vector<SparseVector> rows_;
  std::vector<Intent> labels_;
};

}  // namespace scadas
