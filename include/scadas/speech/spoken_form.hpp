// The words a sentence is spoken as: what the driver says aloud, and what a
// recogniser writes down. "Set it to 55 mph!" -> "set it to fifty five m p h".
//
// One function for three readers: the domain language model is trained on
// the corpus in this form (speech/tools/make_domain_lm.cpp), the evaluation
// speaks it and scores the transcript against it, and the word error rate
// compares in it.
#pragma once

#include <string>
#include <string_view>
#include <vector>

namespace scadas {

// Lower case words separated by single spaces: punctuation dropped (the
// apostrophes of "what's" kept), digits spelled out ("130" -> "one hundred
// thirty"), units as they are said ("km/h" -> "kilometres per hour", "mph" ->
// "m p h", "kph" -> "k p h").
std::string SpokenForm(std::string_view text);

// "thirty five": an integer 0..999 in words.
std::string NumberWords(int n);

std::vector<std::string> SplitWords(std::string_view text);

// Word-level edit distance (substitutions + insertions + deletions) of
// `hypothesis` against `reference`; the word error rate is this over the
// reference's word count.
int WordErrors(const std::vector<std::string>& reference,
               const std::vector<std::string>& hypothesis);

}  // namespace scadas
