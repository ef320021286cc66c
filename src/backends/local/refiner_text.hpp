// The local refiner's reading of normalised speech: whole-word tests over
// the text, the numbers said in it with their units, and the recogniser slips
// and openers removed before the grammar sees it.
//
// Private to scadas_backend_local; the grammar rules build on it.
#pragma once

#include <initializer_list>
#include <regex>
#include <string>
#include <utility>
#include <vector>

namespace scadas::grammar {

constexpr double kMphPerKmh = 0.621371;

// Word tests work on " " + text + " " so a phrase matches whole words only.
class Text {
 public:
  explicit Text(std::string normalized)
      : s_(" " + normalized + " "), plain_(std::move(normalized)) {}
  // Whole-phrase containment.
  bool Has(const char* phrase) const {
    return s_.find(std::string(" ") + phrase + " ") != std::string::npos;
  }
  bool HasAny(std::initializer_list<const char*> phrases) const {
    for (const char* p : phrases) {
      if (Has(p)) return true;
    }
    return false;
  }
  bool StartsWith(const char* phrase) const {
    return s_.rfind(std::string(" ") + phrase + " ", 0) == 0;
  }
  bool StartsWithAny(std::initializer_list<const char*> phrases) const {
    for (const char* p : phrases) {
      if (StartsWith(p)) return true;
    }
    return false;
  }
  bool Matches(const std::regex& re) const { return std::regex_search(s_, re); }
  const std::string& plain() const { return plain_; }
  const std::string& padded() const { return s_; }

 private:
  std::string s_;
  std::string plain_;
};

struct SpokenNumber {
  double value = 0;  // as said
  std::string unit;  // "mph", "km/h" or "" when not said
  double mph() const { return unit == "km/h" ? value * kMphPerKmh : value; }
};

// All numbers in the text with the unit said right after them.
std::vector<SpokenNumber> Numbers(const Text& t);

// Near-homophones a recogniser delivers for the words the grammar keys on
// ("said speed", "lain keeping", "cruz control"), put back word by word.
std::string RepairSlips(const std::string& normalized);

// Openers that carry no request ("okay so", "quick question", "hey car"):
// dropped so that "okay so how's the weather" is not read as an "okay".
std::string StripOpeners(std::string s);

// "km", "kilometres", "metric": the driver speaks of km/h.
bool SaysKmh(const Text& t);

// "set the temperature to 21", "volume up 5": a number for something else.
bool NamesSomethingElse(const Text& t);

// A speed as the refined text shows it: "55 MPH".
std::string Mph(double v);

}  // namespace scadas::grammar
