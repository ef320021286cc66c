// Text cut into sentences: how a reply is spoken sentence by sentence,
// whether it streamed in from a model or was written on board.
#pragma once

#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace scadas {

// Cuts text into sentences as it arrives: a sentence ends at . ! or ?
// followed by white space ("30.5" and "e.g.x" do not end one).
class SentenceSplitter {
 public:
  std::vector<std::string> Feed(std::string_view text);
  // What is left when the text has ended (the last sentence, unterminated).
  std::optional<std::string> Flush();

 private:
  std::string pending_;
};

// A whole text's sentences, as SentenceSplitter would pass them on.
std::vector<std::string> SplitSentences(std::string_view text);

}  // namespace scadas
