// SentenceOut: the reply passed on to TurnInput::on_sentence sentence by
// sentence; private to the agent.
#pragma once

#include <functional>
#include <mutex>
#include <string>
#include <vector>

#include "scadas/agent/agent.hpp"
#include "scadas/core/clock.hpp"
#include "scadas/core/sentences.hpp"
#include "scadas/core/turn_trace.hpp"

namespace scadas {

// The reply passed on sentence by sentence (TurnInput::on_sentence): what
// streamed in during the responder, then whatever of the final reply was
// not passed on yet.
class SentenceOut {
 public:
  SentenceOut(const TurnInput& in, const Clock& clock, TurnTrace* tr)
      : sink_(in.on_sentence), tr_(tr), turn_(clock) {}
  bool on() const { return static_cast<bool>(sink_); }
  void Say(const std::string& sentence) {
    if (!sink_) return;
    std::lock_guard<std::mutex> lock(mu_);
    if (!tr_->first_sentence_ms) tr_->first_sentence_ms = turn_.ms();
    said_.push_back(sentence);
    sink_(sentence);
  }
  void ReplyStarts() { reply_start_ = said_.size(); }
  void Streamed() { tr_->streamed_sentences = static_cast<int>(said_.size() - reply_start_); }
  // Passes on the final reply's sentences past those already said (after a
  // fallback the on-board answer follows what was said, it does not repeat it).
  // When nothing streamed (the local backend, --no-stream), nothing is passed
  // on: the turn's whole reply is the one message, as before streaming.
  void Finish(const std::string& response) {
    if (!sink_ || said_.empty()) return;
    // Cut as the streaming responder cuts its reply, so what streamed
    // matches the start of the final reply sentence for sentence.
    std::vector<std::string> all = SplitSentences(response);
    size_t k = 0;
    while (k < all.size() && k < said_.size() && all[k] == said_[k]) ++k;
    for (size_t i = k; i < all.size(); ++i) Say(all[i]);
  }

 private:
  std::function<void(const std::string&)> sink_;
  TurnTrace* tr_;
  Stopwatch turn_;
  std::mutex mu_;
  std::vector<std::string> said_;
  size_t reply_start_ = 0;
};

}  // namespace scadas
