// Streaming a Chat Completion: server-sent events folded into a
// ChatResponse as they come, the spoken "reply" of a JSON answer taken out
// of the partial text (cut into sentences by core's SentenceSplitter).
#pragma once

#include <functional>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "scadas/backends/openai/llm_client.hpp"
#include "scadas/core/sentences.hpp"  // SentenceSplitter, which the streamed reply is cut with

namespace scadas {

// Reads `data:` events of chat.completion.chunk objects (OpenAI's shape,
// which llama.cpp and Ollama copy): content deltas, tool-call fragments by
// index, the finish reason, usage in the last chunk, `[DONE]`.
class SseChatReader {
 public:
  // `on_content` gets each piece of assistant text as it arrives (may be null).
  explicit SseChatReader(std::function<void(std::string_view)> on_content = nullptr);
  void Feed(std::string_view bytes);
  bool saw_done() const { return done_; }
  bool saw_events() const { return events_ > 0; }
  // The whole response once the stream has ended; an error event or a
  // malformed chunk is kInvalidArgument quoting it.
  Result<ChatResponse> Finish();

 private:
  void Event(const std::string& data);
  std::function<void(std::string_view)> on_content_;
  std::string line_, data_;
  ChatResponse out_;
  struct PartialCall {
    std::string name, arguments;
  };
  std::vector<PartialCall> calls_;
  std::optional<Status> error_;
  bool done_ = false;
  int events_ = 0;
};

// The value of the top-level "reply" string of a JSON object whose text
// arrives in pieces, decoded as far as it has come.
class JsonStringField {
 public:
  explicit JsonStringField(std::string key) : key_(std::move(key)) {}
  // Returns the newly decoded characters of the value (possibly none).
  std::string Feed(std::string_view piece);
  bool complete() const { return state_ == State::kDone; }

 private:
  enum class State { kSeeking, kInValue, kEscape, kUnicode, kDone };
  std::string key_;
  std::string seen_;  // text before the value starts
  State state_ = State::kSeeking;
  std::string unicode_;
};

}  // namespace scadas
