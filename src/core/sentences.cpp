#include "scadas/core/sentences.hpp"

#include <cctype>

namespace scadas {

std::vector<std::string> SentenceSplitter::Feed(std::string_view text) {
  std::vector<std::string> out;
  for (char ch : text) {
    if (std::isspace(static_cast<unsigned char>(ch)) && !pending_.empty() &&
        std::string_view(".!?").find(pending_.back()) != std::string_view::npos) {
      out.push_back(pending_);
      pending_.clear();
      continue;
    }
    if (pending_.empty() && std::isspace(static_cast<unsigned char>(ch))) continue;
    pending_ += ch;
  }
  return out;
}

std::optional<std::string> SentenceSplitter::Flush() {
  while (!pending_.empty() && std::isspace(static_cast<unsigned char>(pending_.back())))
    pending_.pop_back();
  if (pending_.empty()) return std::nullopt;
  std::string s = std::move(pending_);
  pending_.clear();
  return s;
}

std::vector<std::string> SplitSentences(std::string_view text) {
  SentenceSplitter split;
  std::vector<std::string> out = split.Feed(text);
  if (std::optional<std::string> last = split.Flush()) out.push_back(*last);
  return out;
}

}  // namespace scadas
