// Normalisation of spoken English as a speech recogniser delivers it.
#include <array>
#include <cctype>
#include <sstream>
#include <string>
#include <unordered_map>
#include <vector>

#include "scadas/core/refiner.hpp"
#include "scadas/core/utterance.hpp"

namespace scadas {
namespace {

const std::unordered_map<std::string, int>& SmallNumbers() {
  static const std::unordered_map<std::string, int> k = {
      {"zero", 0},      {"oh", 0},       {"one", 1},      {"two", 2},        {"three", 3},
      {"four", 4},      {"five", 5},     {"six", 6},      {"seven", 7},      {"eight", 8},
      {"nine", 9},      {"ten", 10},     {"eleven", 11},  {"twelve", 12},    {"thirteen", 13},
      {"fourteen", 14}, {"fifteen", 15}, {"sixteen", 16}, {"seventeen", 17}, {"eighteen", 18},
      {"nineteen", 19}};
  return k;
}
const std::unordered_map<std::string, int>& Tens() {
  static const std::unordered_map<std::string, int> k = {
      {"twenty", 20}, {"thirty", 30},  {"forty", 40},  {"fourty", 40}, {"fifty", 50},
      {"sixty", 60},  {"seventy", 70}, {"eighty", 80}, {"ninety", 90}};
  return k;
}

// Multi-word spellings folded into one token before anything else, so that
// later rules see a single word ("kmh", "mph").
constexpr std::array<std::pair<const char*, const char*>, 15> kPhraseFolds = {{
    {"kilometers per hour", "kmh"},
    {"kilometres per hour", "kmh"},
    {"kilometers an hour", "kmh"},
    {"kilometres an hour", "kmh"},
    {"km per hour", "kmh"},
    {"km an hour", "kmh"},
    {"miles per hour", "mph"},
    {"miles an hour", "mph"},
    {"mile per hour", "mph"},
    {"you know", " "},
    {"i mean", " "},
    {"a hundred", "one hundred"},
    // Units spelled out letter by letter by the recogniser.
    {" k m h", " kmh"},
    {" k p h", " kmh"},
    {" m p h", " mph"},
}};

const std::unordered_map<std::string, std::string>& Contractions() {
  static const std::unordered_map<std::string, std::string> k = {{"what's", "what is"},
                                                                 {"whats", "what is"},
                                                                 {"how's", "how is"},
                                                                 {"hows", "how is"},
                                                                 {"that's", "that is"},
                                                                 {"thats", "that is"},
                                                                 {"it's", "it is"},
                                                                 {"there's", "there is"},
                                                                 {"theres", "there is"},
                                                                 {"i'd", "i would"},
                                                                 {"i'm", "i am"},
                                                                 {"im", "i am"},
                                                                 {"don't", "do not"},
                                                                 {"dont", "do not"},
                                                                 {"doesn't", "does not"},
                                                                 {"let's", "let us"},
                                                                 {"lets", "let us"},
                                                                 {"can't", "cannot"},
                                                                 {"cant", "cannot"},
                                                                 {"won't", "will not"},
                                                                 {"isn't", "is not"},
                                                                 {"isnt", "is not"},
                                                                 {"i've", "i have"},
                                                                 {"ive", "i have"},
                                                                 {"we're", "we are"},
                                                                 {"you're", "you are"},
                                                                 {"where's", "where is"},
                                                                 {"who's", "who is"},
                                                                 {"shouldn't", "should not"},
                                                                 {"wouldn't", "would not"},
                                                                 {"didn't", "did not"},
                                                                 {"y'know", " "},
                                                                 {"gonna", "going to"},
                                                                 {"wanna", "want to"},
                                                                 {"gotta", "got to"},
                                                                 {"kph", "kmh"},
                                                                 {"kmph", "kmh"},
                                                                 {"k/h", "kmh"},
                                                                 {"km/h", "kmh"},
                                                                 {"kmhr", "kmh"},
                                                                 {"m.p.h", "mph"},
                                                                 {"mph.", "mph"}};
  return k;
}

const std::unordered_map<std::string, bool>& Fillers() {
  static const std::unordered_map<std::string, bool> k = {
      {"um", true}, {"umm", true},    {"uh", true},     {"uhh", true}, {"uhm", true},
      {"er", true}, {"erm", true},    {"hmm", true},    {"hm", true},  {"ah", true},
      {"mm", true}, {"please", true}, {"kindly", true}, {"hey", true}, {"car", false}};
  return k;
}

std::vector<std::string> Split(const std::string& s) {
  std::vector<std::string> out;
  std::istringstream in(s);
  for (std::string w; in >> w;) out.push_back(w);
  return out;
}

// Folds runs of number words into digits: "one hundred and ten" -> "110",
// "forty five" -> "45", "thirty-five" (after hyphen split) -> "35".
// A number takes "hundred" once: "one hundred one hundred" is 101 then the
// word "hundred", not 10100 (a run of them would overflow an int).
std::vector<std::string> FoldNumbers(const std::vector<std::string>& words) {
  enum class Last { kNone, kUnit, kTeen, kTens, kHundred, kAnd };
  auto is_number_word = [](const std::string& w) {
    return (SmallNumbers().count(w) > 0 && w != "oh") || Tens().count(w) > 0;
  };
  std::vector<std::string> out;
  size_t i = 0;
  while (i < words.size()) {
    int current = 0;
    Last last = Last::kNone;
    bool has_hundred = false;
    size_t j = i;
    for (; j < words.size(); ++j) {
      const std::string& w = words[j];
      bool open = last == Last::kNone || last == Last::kHundred || last == Last::kAnd;
      if (auto it = SmallNumbers().find(w); it != SmallNumbers().end()) {
        bool unit = it->second < 10;
        // "oh" is a digit only inside a number; "five five" is two numbers.
        if (w == "oh" && last == Last::kNone) break;
        if (unit ? !(open || last == Last::kTens) : !open) break;
        current += it->second;
        last = unit ? Last::kUnit : Last::kTeen;
      } else if (auto t = Tens().find(w); t != Tens().end()) {
        if (!open) break;
        current += t->second;
        last = Last::kTens;
      } else if (w == "hundred" && last == Last::kUnit && !has_hundred) {
        current *= 100;
        has_hundred = true;
        last = Last::kHundred;
      } else if (w == "and" && last == Last::kHundred && j + 1 < words.size() &&
                 is_number_word(words[j + 1])) {
        last = Last::kAnd;
      } else {
        break;
      }
    }
    if (j > i) {
      out.push_back(std::to_string(current));
      i = j;
    } else {
      out.push_back(words[i]);
      ++i;
    }
  }
  return out;
}

}  // namespace

std::string NormalizeUtterance(std::string_view utterance) {
  std::string s;
  s.reserve(utterance.size() + 8);
  for (size_t i = 0; i < utterance.size(); ++i) {
    unsigned char c = static_cast<unsigned char>(utterance[i]);
    // Typographic apostrophe (U+2019, UTF-8 E2 80 99) to ASCII.
    if (c == 0xE2 && i + 2 < utterance.size() &&
        static_cast<unsigned char>(utterance[i + 1]) == 0x80 &&
        static_cast<unsigned char>(utterance[i + 2]) == 0x99) {
      s += '\'';
      i += 2;
      continue;
    }
    s += static_cast<char>(std::tolower(c));
  }
  for (const auto& [from, to] : kPhraseFolds) {
    for (size_t p = s.find(from); p != std::string::npos; p = s.find(from, p + 1)) {
      s.replace(p, std::string(from).size(), to);
    }
  }
  // First pass on words with punctuation still attached, for contractions and
  // unit spellings that contain it ("what's", "km/h").
  std::vector<std::string> words;
  for (std::string w : Split(s)) {
    while (!w.empty() && (w.back() == '.' || w.back() == ',' || w.back() == '?' ||
                          w.back() == '!' || w.back() == ';' || w.back() == ':')) {
      w.pop_back();
    }
    if (auto it = Contractions().find(w); it != Contractions().end()) w = it->second;
    // Keep letters, digits, '.' inside numbers; everything else splits words.
    std::string clean;
    for (size_t i = 0; i < w.size(); ++i) {
      char c = w[i];
      bool decimal_point = c == '.' && i > 0 && i + 1 < w.size() &&
                           std::isdigit(static_cast<unsigned char>(w[i - 1])) &&
                           std::isdigit(static_cast<unsigned char>(w[i + 1]));
      if (std::isalnum(static_cast<unsigned char>(c)) || decimal_point) {
        clean += c;
      } else if (c != '\'') {
        clean += ' ';
      }
    }
    for (std::string part : Split(clean)) {
      // "35mph" / "60kmh" glued by the recogniser.
      size_t d = 0;
      while (d < part.size() &&
             (std::isdigit(static_cast<unsigned char>(part[d])) || part[d] == '.'))
        ++d;
      if (d > 0 && d < part.size()) {
        words.push_back(part.substr(0, d));
        part = part.substr(d);
      }
      if (auto it = Contractions().find(part); it != Contractions().end()) {
        for (auto& x : Split(it->second)) words.push_back(x);
        continue;
      }
      auto f = Fillers().find(part);
      if (f != Fillers().end() && f->second) continue;
      words.push_back(part);
    }
  }
  words = FoldNumbers(words);
  std::string out;
  for (const auto& w : words) {
    if (!out.empty()) out += ' ';
    out += w;
  }
  return out;
}

bool IsFillerWord(std::string_view word) {
  const auto f = Fillers().find(std::string(word));
  return f != Fillers().end() && f->second;
}

}  // namespace scadas
