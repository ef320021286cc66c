#include "scadas/backends/local/intent_classifier.hpp"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <map>

#include "scadas/core/utterance.hpp"

namespace scadas {
namespace {

constexpr int kNeighbours = 5;
// Below these the guess is noise: tuned on the train split by leave-one-out
// (docs/refiner.md), never on the held-out fifth.
constexpr double kMinConfidence = 0.7;
constexpr double kMinSimilarity = 0.45;
// Filling in where the grammar found nothing may rest on a more distant
// neighbour if the vote is clearer: precision on unseen train rows is the
// same (about 98%), and a wrong fill-in costs no more than "unknown" did.
constexpr double kFillInConfidence = 0.8;
constexpr double kFillInSimilarity = 0.3;

// Replies to a proposal only make sense while one is pending.
bool NeedsPending(Intent i) {
  return i == Intent::kConfirm || i == Intent::kReject || i == Intent::kModify;
}

// The features of normalised text: words, word pairs and character 3- to
// 5-grams (which survive recogniser slips such as "sped" for "speed"), with
// every digit turned into '#' so "set 45" resembles "set 60".
std::vector<std::string> Features(std::string_view utterance,
                                  const std::optional<std::string>& pending) {
  std::string text = NormalizeUtterance(utterance);
  for (char& c : text) {
    if (std::isdigit(static_cast<unsigned char>(c))) c = '#';
  }
  std::vector<std::string> out;
  std::vector<std::string> words;
  for (size_t i = 0; i < text.size();) {
    size_t j = text.find(' ', i);
    if (j == std::string::npos) j = text.size();
    if (j > i) words.push_back(text.substr(i, j - i));
    i = j + 1;
  }
  for (size_t i = 0; i < words.size(); ++i) {
    out.push_back("w:" + words[i]);
    if (i + 1 < words.size()) out.push_back("b:" + words[i] + "_" + words[i + 1]);
  }
  const std::string padded = " " + text + " ";
  for (size_t n = 3; n <= 5; ++n) {
    for (size_t i = 0; i + n <= padded.size(); ++i) out.push_back("c:" + padded.substr(i, n));
  }
  out.push_back(pending ? "p:" + *pending : "p:none");
  return out;
}

float Dot(const std::vector<std::pair<int, float>>& a,
          const std::vector<std::pair<int, float>>& b) {
  float s = 0;
  size_t i = 0, j = 0;
  while (i < a.size() && j < b.size()) {
    if (a[i].first == b[j].first) {
      s += a[i++].second * b[j++].second;
    } else if (a[i].first < b[j].first) {
      ++i;
    } else {
      ++j;
    }
  }
  return s;
}

}  // namespace

bool IntentGuess::Confident() const {
  return confidence >= kMinConfidence && similarity >= kMinSimilarity;
}

bool IntentGuess::FillsIn() const {
  return Confident() || (confidence >= kFillInConfidence && similarity >= kFillInSimilarity);
}

IntentClassifier::SparseVector IntentClassifier::Vectorize(
    std::string_view utterance, const std::optional<std::string>& pending) const {
  std::map<int, float> counts;
  for (const std::string& f : Features(utterance, pending)) {
    // Features no training row had carry no weight.
    if (auto it = vocabulary_.find(f); it != vocabulary_.end()) counts[it->second] += 1;
  }
  SparseVector v(counts.begin(), counts.end());
  for (auto& [id, tf] : v) tf = 1 + std::log(tf);  // sublinear: a repeated n-gram says little more
  return v;
}

IntentClassifier IntentClassifier::Train(const std::vector<Paraphrase>& rows) {
  IntentClassifier c;
  for (const Paraphrase& p : rows) {
    for (std::string& f : Features(p.utterance, p.pending)) {
      c.vocabulary_.emplace(std::move(f), static_cast<int>(c.vocabulary_.size()));
    }
  }
  std::vector<SparseVector> raw;
  for (const Paraphrase& p : rows) {
    raw.push_back(c.Vectorize(p.utterance, p.pending));
    c.labels_.push_back(p.intent);
  }
  std::vector<int> df(c.vocabulary_.size(), 0);
  for (const auto& v : raw) {
    for (const auto& [id, tf] : v) ++df[id];
  }
  c.idf_.resize(df.size());
  const double n = static_cast<double>(rows.size());
  for (size_t i = 0; i < df.size(); ++i) {
    c.idf_[i] = static_cast<float>(std::log((1 + n) / (1 + df[i])) + 1);
  }
  for (auto& v : raw) {
    float norm = 0;
    for (auto& [id, w] : v) {
      w *= c.idf_[id];
      norm += w * w;
    }
    norm = std::sqrt(norm);
    if (norm > 0) {
      for (auto& [id, w] : v) w /= norm;
    }
    c.rows_.push_back(std::move(v));
  }
  return c;
}

const IntentClassifier& IntentClassifier::Default() {
  static const IntentClassifier k = [] {
    std::vector<Paraphrase> train;
    for (const Paraphrase& p : EmbeddedParaphrases()) {
      if (!p.heldout) train.push_back(p);
    }
    return Train(train);
  }();
  return k;
}

IntentGuess IntentClassifier::Classify(std::string_view utterance,
                                       const std::optional<std::string>& pending) const {
  IntentGuess guess;
  SparseVector q = Vectorize(utterance, pending);
  float norm = 0;
  for (auto& [id, w] : q) {
    w *= idf_[id];
    norm += w * w;
  }
  if (norm <= 0) return guess;
  norm = std::sqrt(norm);
  for (auto& [id, w] : q) w /= norm;

  std::vector<std::pair<float, size_t>> sims;
  for (size_t i = 0; i < rows_.size(); ++i) {
    if (!pending && NeedsPending(labels_[i])) continue;
    sims.emplace_back(Dot(q, rows_[i]), i);
  }
  if (sims.empty()) return guess;
  const size_t k = std::min<size_t>(kNeighbours, sims.size());
  std::partial_sort(sims.begin(), sims.begin() + static_cast<std::ptrdiff_t>(k), sims.end(),
                    [](const auto& a, const auto& b) {
                      return a.first != b.first ? a.first > b.first : a.second < b.second;
                    });
  std::map<Intent, double> votes;
  double total = 0;
  for (size_t i = 0; i < k; ++i) {
    votes[labels_[sims[i].second]] += sims[i].first;
    total += sims[i].first;
  }
  double best = 0;
  for (const auto& [intent, v] : votes) {
    if (v > best) {
      best = v;
      guess.intent = intent;
    }
  }
  guess.confidence = total > 0 ? best / total : 0;
  guess.similarity = sims[0].first;
  return guess;
}

}  // namespace scadas
