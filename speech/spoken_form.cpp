#include "scadas/speech/spoken_form.hpp"

#include <algorithm>
#include <cctype>
#include <unordered_map>

namespace scadas {
namespace {

const char* const kOnes[] = {"zero",    "one",     "two",       "three",    "four",
                             "five",    "six",     "seven",     "eight",    "nine",
                             "ten",     "eleven",  "twelve",    "thirteen", "fourteen",
                             "fifteen", "sixteen", "seventeen", "eighteen", "nineteen"};
const char* const kTens[] = {"",      "",      "twenty",  "thirty", "forty",
                             "fifty", "sixty", "seventy", "eighty", "ninety"};

// Written forms that are said differently, after lower-casing.
const std::unordered_map<std::string, std::string>& Said() {
  static const std::unordered_map<std::string, std::string> k = {{"km/h", "kilometres per hour"},
                                                                 {"kmh", "k m h"},
                                                                 {"kph", "k p h"},
                                                                 {"mph", "m p h"},
                                                                 {"km", "kilometres"},
                                                                 {"&", "and"}};
  return k;
}

}  // namespace

std::string NumberWords(int n) {
  if (n < 0) return "minus " + NumberWords(-n);
  if (n < 20) return kOnes[n];
  if (n < 100) return std::string(kTens[n / 10]) + (n % 10 ? " " + NumberWords(n % 10) : "");
  if (n < 1000) {
    return NumberWords(n / 100) + " hundred" + (n % 100 ? " " + NumberWords(n % 100) : "");
  }
  return NumberWords(n / 1000) + " thousand" + (n % 1000 ? " " + NumberWords(n % 1000) : "");
}

std::vector<std::string> SplitWords(std::string_view text) {
  std::vector<std::string> out;
  size_t i = 0;
  while (i < text.size()) {
    while (i < text.size() && text[i] == ' ') ++i;
    size_t j = i;
    while (j < text.size() && text[j] != ' ') ++j;
    if (j > i) out.emplace_back(text.substr(i, j - i));
    i = j;
  }
  return out;
}

std::string SpokenForm(std::string_view text) {
  std::string lower;
  for (char c : text)
    lower.push_back(static_cast<char>(std::tolower(static_cast<unsigned char>(c))));
  // Whitespace-separated tokens; "km/h" is looked up before '/' splits it.
  std::string spaced;
  for (char c : lower) spaced.push_back(std::isspace(static_cast<unsigned char>(c)) ? ' ' : c);
  std::string out;
  auto emit = [&out](const std::string& w) {
    if (w.empty()) return;
    if (!out.empty()) out += ' ';
    out += w;
  };
  for (std::string token : SplitWords(spaced)) {
    // Trailing and leading punctuation off ("fog?", "ok,", "(please)").
    auto strip = [](char c) { return !std::isalnum(static_cast<unsigned char>(c)) && c != '/'; };
    while (!token.empty() && strip(token.back())) token.pop_back();
    while (!token.empty() && strip(token.front())) token.erase(token.begin());
    if (auto s = Said().find(token); s != Said().end()) {
      emit(s->second);
      continue;
    }
    // Inside a token: letters and apostrophes stay, digits run into
    // numbers, anything else ('-', '/', '.') separates words.
    std::string word;
    size_t i = 0;
    while (i <= token.size()) {
      const char c = i < token.size() ? token[i] : ' ';
      if (std::isdigit(static_cast<unsigned char>(c))) {
        emit(word);
        word.clear();
        size_t j = i;
        while (j < token.size() && std::isdigit(static_cast<unsigned char>(token[j]))) ++j;
        const std::string digits = token.substr(i, j - i);
        emit(digits.size() <= 6 ? NumberWords(std::stoi(digits)) : digits);
        // "55mph", "40kmh": the unit after the digits is said as a word.
        size_t k = j;
        while (k < token.size() && std::isalpha(static_cast<unsigned char>(token[k]))) ++k;
        if (auto s = Said().find(token.substr(j, k - j)); k > j && s != Said().end()) {
          emit(s->second);
          j = k;
        }
        i = j;
        continue;
      }
      if (std::isalpha(static_cast<unsigned char>(c)) || (c == '\'' && !word.empty())) {
        word.push_back(c);
      } else {
        while (!word.empty() && word.back() == '\'') word.pop_back();
        if (auto s = Said().find(word); s != Said().end()) word = s->second;
        emit(word);
        word.clear();
      }
      ++i;
    }
  }
  return out;
}

int WordErrors(const std::vector<std::string>& ref, const std::vector<std::string>& hyp) {
  std::vector<int> row(hyp.size() + 1), next(hyp.size() + 1);
  for (size_t j = 0; j <= hyp.size(); ++j) row[j] = static_cast<int>(j);
  for (size_t i = 1; i <= ref.size(); ++i) {
    next[0] = static_cast<int>(i);
    for (size_t j = 1; j <= hyp.size(); ++j) {
      next[j] = std::min({row[j] + 1, next[j - 1] + 1, row[j - 1] + (ref[i - 1] != hyp[j - 1])});
    }
    std::swap(row, next);
  }
  return row[hyp.size()];
}

}  // namespace scadas
