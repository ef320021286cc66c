// Reading normalised speech for the local refiner (see refiner_text.hpp).
#include "refiner_text.hpp"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <utility>

namespace scadas::grammar {

// No speed, gap or change anyone means has more digits than this; a longer
// run of digits (a recogniser's garble, or 400 nines) is not read as a
// number, so the refiner asks for the value instead of guessing one.
constexpr size_t kMaxNumberDigits = 6;

std::vector<SpokenNumber> Numbers(const Text& t) {
  static const std::regex kNum(
      R"( (\d+(?:\.\d+)?)(?= ((?:mph|kmh|miles|km|kilometers|kilometres))?))");
  std::vector<SpokenNumber> out;
  for (auto it = std::sregex_iterator(t.padded().begin(), t.padded().end(), kNum);
       it != std::sregex_iterator(); ++it) {
    const std::string digits = (*it)[1].str();
    const size_t whole_end = std::min(digits.find('.'), digits.size());
    const size_t first_significant = std::min(digits.find_first_not_of('0'), whole_end);
    if (whole_end - first_significant > kMaxNumberDigits) continue;
    SpokenNumber n;
    n.value = std::strtod(digits.c_str(), nullptr);
    std::string u = (*it)[2].matched ? (*it)[2].str() : "";
    if (u == "kmh" || u == "km" || u == "kilometers" || u == "kilometres")
      n.unit = "km/h";
    else if (u == "mph" || u == "miles")
      n.unit = "mph";
    out.push_back(n);
  }
  return out;
}

std::string RepairSlips(const std::string& normalized) {
  static const std::pair<const char*, const char*> kSlips[] = {
      {" said speed ", " set speed "},
      {" sit speed ", " set speed "},
      {" sit the ", " set the "},
      {" sped ", " speed "},
      {" lain ", " lane "},
      {" cruz ", " cruise "},
      {" crews ", " cruise "},
      {" distant ", " distance "},
      {" follow in ", " following "},
      {" whether ", " weather "},
      {" reckon mend ", " recommend "},
      {" be for ", " before "},
      {" fast her ", " faster "},
      {" lane keep in ", " lane keeping "},
  };
  std::string s = " " + normalized + " ";
  for (const auto& [from, to] : kSlips) {
    for (size_t p = s.find(from); p != std::string::npos; p = s.find(from, p)) {
      s.replace(p, std::string(from).size(), to);
    }
  }
  // "set speed too 50" / "set speed 2 50": "to" heard as a number word.
  static const std::regex kToBeforeNumber(R"( (too|2) (\d{2,3}) )");
  s = std::regex_replace(s, kToBeforeNumber, " to $2 ");
  return s.substr(1, s.size() - 2);
}

std::string StripOpeners(std::string s) {
  static const char* const kOpeners[] = {"okay so ",
                                         "ok so ",
                                         "alright so ",
                                         "so ",
                                         "right ",
                                         "well ",
                                         "car ",
                                         "quick question ",
                                         "just wondering ",
                                         "i was wondering ",
                                         "i wonder ",
                                         "like ",
                                         "just ",
                                         "oh "};
  for (bool again = true; again;) {
    again = false;
    for (const char* o : kOpeners) {
      const std::string opener(o);
      if (s.size() > opener.size() && s.compare(0, opener.size(), opener) == 0) {
        s.erase(0, opener.size());
        again = true;
      }
    }
  }
  return s;
}

bool SaysKmh(const Text& t) {
  return t.HasAny({"kmh", "km", "kilometers", "kilometres", "metric"});
}

bool NamesSomethingElse(const Text& t) {
  return t.HasAny({"temperature", "degrees", "volume", "fan",     "ac",      "heat",
                   "heater",      "alarm",   "timer",  "radio",   "station", "channel",
                   "track",       "song",    "window", "seat",    "exit",    "miles to",
                   "fuel",        "battery", "range",  "minutes", "oclock"});
}

std::string Mph(double v) { return std::to_string(std::lround(v)) + " MPH"; }

}  // namespace scadas::grammar
