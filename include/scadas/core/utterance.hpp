// Speech-recogniser text as every module reads it.
#pragma once

#include <string>
#include <string_view>

namespace scadas {

// Utterance normalisation as the local refiner applies it, exposed for tests
// and for the memory/audit modules: lower case, punctuation dropped, fillers
// removed, contractions expanded, number words turned into digits
// ("um forty five please" -> "45").
std::string NormalizeUtterance(std::string_view utterance);

// A word the normalisation drops as filler ("um", "uh", "please"): it carries
// nothing the refiner reads, so the recogniser's confidence leaves it out.
bool IsFillerWord(std::string_view word);

}  // namespace scadas
