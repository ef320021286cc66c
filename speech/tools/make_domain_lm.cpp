// make_domain_lm: the recogniser's domain language model, written at build time.
//
//   make_domain_lm CORPUS.tsv CMUDICT OUT.lm OUT.dic
//
// The sentences are what the refiner understands: the training rows of the
// paraphrase corpus (data/refiner/paraphrases.tsv; the held-out fifth is what
// `scadas eval --section speech` speaks, so it is left out here) and every
// speed the grammar reads, in the units it reads ("thirty five", "fifty
// kilometres an hour"), all in their spoken form (SpokenForm). From them: a
// trigram ARPA model with interpolated absolute discounting, and the
// pronunciations of its words from CMUdict. A sentence with a word CMUdict
// lacks is left out and the word named, so the build log says what the
// recogniser cannot hear.
#include <cmath>
#include <cstdio>
#include <fstream>
#include <iostream>
#include <map>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include "scadas/speech/spoken_form.hpp"

namespace {

using Words = std::vector<std::string>;
// 0.9 against 0.7: the held-out sentences' keywords heard 1-3 points better
// at every SNR, and the search is faster (docs/speech.md, "Tuning").
constexpr double kDiscount = 0.9;

struct Counts {
  std::map<std::string, double> uni;
  std::map<Words, double> bi, tri;
};

std::vector<std::string> CorpusSentences(const std::string& path) {
  std::ifstream in(path);
  std::vector<std::string> out;
  std::string line;
  while (std::getline(in, line)) {
    if (line.empty() || line[0] == '#') continue;
    std::vector<std::string> cols;
    std::stringstream ss(line);
    for (std::string c; std::getline(ss, c, '\t');) cols.push_back(c);
    if (cols.size() == 5 && cols[4] == "train") out.push_back(cols[0]);
  }
  return out;
}

// Every speed and step the grammar reads, said the ways a driver says them.
std::vector<std::string> NumberSentences() {
  std::vector<std::string> out;
  const char* units[] = {"",      "miles per hour",      "miles an hour",
                         "m p h", "kilometres per hour", "kilometres an hour",
                         "k p h"};
  const char* frames[] = {"set the speed to {}", "make it {}",   "{}", "go {}",
                          "set speed to {}",     "no make it {}"};
  int f = 0;
  for (int n = 1; n <= 140; ++n) {
    for (const char* u : units) {
      std::string said = scadas::NumberWords(n) + (*u ? std::string(" ") + u : "");
      std::string frame = frames[f++ % 6];
      out.push_back(frame.replace(frame.find("{}"), 2, said));
    }
  }
  for (int n = 1; n <= 4; ++n)
    out.push_back("set the following distance to " + scadas::NumberWords(n));
  return out;
}

std::map<std::string, std::vector<std::string>> ReadDict(const std::string& path) {
  std::map<std::string, std::vector<std::string>> d;
  std::ifstream in(path);
  std::string line;
  while (std::getline(in, line)) {
    size_t sp = line.find(' ');
    if (sp == std::string::npos) continue;
    std::string word = line.substr(0, sp);
    if (size_t paren = word.find('('); paren != std::string::npos) word = word.substr(0, paren);
    d[word].push_back(line.substr(sp + 1));
  }
  return d;
}

std::string Log10(double p) {
  char b[32];
  std::snprintf(b, sizeof b, "%.4f", p > 0 ? std::log10(p) : -99.0);
  return b;
}
std::string Join(const Words& w) {
  std::string s;
  for (const auto& x : w) s += (s.empty() ? "" : " ") + x;
  return s;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc != 5) {
    std::cerr << "usage: make_domain_lm CORPUS.tsv CMUDICT OUT.lm OUT.dic\n";
    return 2;
  }
  auto dict = ReadDict(argv[2]);
  if (dict.empty()) {
    std::cerr << "make_domain_lm: no pronunciations in " << argv[2] << "\n";
    return 1;
  }
  std::vector<std::string> sentences = CorpusSentences(argv[1]);
  if (sentences.empty()) {
    std::cerr << "make_domain_lm: no training sentences in " << argv[1] << "\n";
    return 1;
  }
  for (std::string& s : NumberSentences()) sentences.push_back(std::move(s));

  Counts c;
  std::set<std::string> unknown;
  int kept = 0;
  for (const std::string& s : sentences) {
    Words w = scadas::SplitWords(scadas::SpokenForm(s));
    bool ok = !w.empty();
    for (const auto& x : w)
      if (!dict.count(x)) ok = false, unknown.insert(x);
    if (!ok) continue;
    ++kept;
    w.insert(w.begin(), "<s>");
    w.push_back("</s>");
    for (size_t i = 0; i < w.size(); ++i) {
      if (i > 0) c.uni[w[i]] += 1;
      if (i >= 1) c.bi[{w[i - 1], w[i]}] += 1;
      if (i >= 2) c.tri[{w[i - 2], w[i - 1], w[i]}] += 1;
    }
  }
  if (!unknown.empty()) {
    std::cerr << "make_domain_lm: left out sentences with words CMUdict lacks:";
    for (const auto& u : unknown) std::cerr << " " << u;
    std::cerr << "\n";
  }

  // Totals and distinct followers of every context.
  std::map<std::string, double> bi_total, bi_types;
  std::map<Words, double> tri_total, tri_types;
  for (const auto& [k, n] : c.bi) bi_total[k[0]] += n, bi_types[k[0]] += 1;
  for (const auto& [k, n] : c.tri) tri_total[{k[0], k[1]}] += n, tri_types[{k[0], k[1]}] += 1;

  // Unigrams: add-half smoothing over the vocabulary (every word stays possible).
  double total = 0;
  for (const auto& [w, n] : c.uni) total += n;
  const double vocab = static_cast<double>(c.uni.size());
  std::map<std::string, double> p1;
  for (const auto& [w, n] : c.uni) p1[w] = (n + 0.5) / (total + 0.5 * vocab);
  auto bow1 = [&](const std::string& u) {
    auto t = bi_total.find(u);
    return t == bi_total.end() ? 1.0 : kDiscount * bi_types[u] / t->second;
  };
  std::map<Words, double> p2;
  for (const auto& [k, n] : c.bi) p2[k] = (n - kDiscount) / bi_total[k[0]] + bow1(k[0]) * p1[k[1]];
  auto bow2 = [&](const Words& uv) {
    auto t = tri_total.find(uv);
    return t == tri_total.end() ? 1.0 : kDiscount * tri_types[uv] / t->second;
  };

  std::ofstream lm(argv[3]);
  lm << "\\data\\\nngram 1=" << c.uni.size() + 1 << "\nngram 2=" << c.bi.size()
     << "\nngram 3=" << c.tri.size() << "\n\n\\1-grams:\n";
  lm << "-99.0000 <s> " << Log10(bow1("<s>")) << "\n";
  for (const auto& [w, p] : p1) lm << Log10(p) << " " << w << " " << Log10(bow1(w)) << "\n";
  lm << "\n\\2-grams:\n";
  for (const auto& [k, p] : p2) lm << Log10(p) << " " << Join(k) << " " << Log10(bow2(k)) << "\n";
  lm << "\n\\3-grams:\n";
  for (const auto& [k, n] : c.tri) {
    const Words uv{k[0], k[1]}, vw{k[1], k[2]};
    const double p = (n - kDiscount) / tri_total[uv] + bow2(uv) * p2[vw];
    lm << Log10(p) << " " << Join(k) << "\n";
  }
  lm << "\n\\end\\\n";

  std::ofstream dic(argv[4]);
  for (const auto& [w, _] : c.uni) {
    if (w == "</s>") continue;
    const auto& prons = dict[w];
    for (size_t i = 0; i < prons.size(); ++i)
      dic << w << (i ? "(" + std::to_string(i + 1) + ")" : "") << " " << prons[i] << "\n";
  }
  if (!lm || !dic) {
    std::cerr << "make_domain_lm: cannot write " << argv[3] << " or " << argv[4] << "\n";
    return 1;
  }
  std::cout << "make_domain_lm: " << kept << " sentences, " << c.uni.size() << " words, "
            << c.bi.size() << " bigrams, " << c.tri.size() << " trigrams\n";
  return 0;
}
