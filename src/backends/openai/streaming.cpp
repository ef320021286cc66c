#include "scadas/backends/openai/streaming.hpp"

#include <cctype>
#include <nlohmann/json.hpp>

namespace scadas {

SseChatReader::SseChatReader(std::function<void(std::string_view)> on_content)
    : on_content_(std::move(on_content)) {}

void SseChatReader::Feed(std::string_view bytes) {
  for (char ch : bytes) {
    if (ch != '\n') {
      line_ += ch;
      continue;
    }
    if (!line_.empty() && line_.back() == '\r') line_.pop_back();
    if (line_.empty()) {  // a blank line ends an event
      if (!data_.empty()) Event(data_);
      data_.clear();
    } else if (line_.rfind("data:", 0) == 0) {
      std::string v = line_.substr(5);
      if (!v.empty() && v[0] == ' ') v.erase(0, 1);
      if (!data_.empty()) data_ += "\n";
      data_ += v;
    }  // "event:", "id:", ": comment" lines carry nothing we use
    line_.clear();
  }
}

void SseChatReader::Event(const std::string& data) {
  if (done_ || error_) return;
  if (data == "[DONE]") {
    done_ = true;
    return;
  }
  ++events_;
  auto j = nlohmann::json::parse(data, nullptr, false);
  if (j.is_discarded() || !j.is_object()) {
    error_ = Status::InvalidArgument("the model server streamed a chunk that is not JSON: " +
                                     data.substr(0, 80));
    return;
  }
  if (j.contains("error")) {
    const auto& e = j["error"];
    std::string m = e.is_object() && e.contains("message") && e["message"].is_string()
                        ? e["message"].get<std::string>()
                        : e.dump();
    error_ = Status::InvalidArgument("the model server streamed an error: " + m);
    return;
  }
  try {
    if (j.contains("usage") && j["usage"].is_object()) {
      Result<ChatUsage> u = ChatUsageFromJson(j["usage"]);
      if (!u.ok()) {
        error_ = u.status();
        return;
      }
      out_.usage = *u;
    }
    if (!j.contains("choices") || !j["choices"].is_array() || j["choices"].empty()) return;
    const auto& choice = j["choices"][0];
    if (choice.contains("finish_reason") && choice["finish_reason"].is_string())
      out_.finish_reason = choice["finish_reason"].get<std::string>();
    if (!choice.contains("delta") || !choice["delta"].is_object()) return;
    const auto& d = choice["delta"];
    if (d.contains("content") && d["content"].is_string()) {
      std::string piece = d["content"].get<std::string>();
      out_.content += piece;
      if (on_content_ && !piece.empty()) on_content_(piece);
    }
    if (d.contains("tool_calls") && d["tool_calls"].is_array()) {
      for (const auto& tc : d["tool_calls"]) {
        size_t i = tc.value("index", 0);
        if (i > 16) {
          error_ = Status::InvalidArgument("the model server streamed tool call index " +
                                           std::to_string(i));
          return;
        }
        if (calls_.size() <= i) calls_.resize(i + 1);
        if (!tc.contains("function") || !tc["function"].is_object()) continue;
        const auto& f = tc["function"];
        if (f.contains("name") && f["name"].is_string())
          calls_[i].name += f["name"].get<std::string>();
        if (f.contains("arguments") && f["arguments"].is_string())
          calls_[i].arguments += f["arguments"].get<std::string>();
      }
    }
  } catch (const nlohmann::json::exception& e) {
    error_ = Status::InvalidArgument(std::string("the model server streamed a malformed chunk: ") +
                                     e.what());
  }
}

Result<ChatResponse> SseChatReader::Finish() {
  Feed("\n\n");  // an event the server did not close with a blank line
  if (error_) return *error_;
  if (events_ == 0) return Status::InvalidArgument("the model server's stream held no events");
  ChatResponse r = out_;
  for (const PartialCall& c : calls_) {
    // The same shape the whole-reply parser reads, so one validation path.
    nlohmann::json fn = {{"name", c.name}, {"arguments", c.arguments}};
    Result<FunctionCall> call = FunctionCallFromJson(fn);
    if (!call.ok())
      return Status::InvalidArgument("the model's tool call: " + call.status().message());
    r.tool_calls.push_back(std::move(*call));
  }
  return r;
}

std::string JsonStringField::Feed(std::string_view piece) {
  std::string out;
  for (char ch : piece) {
    switch (state_) {
      case State::kSeeking: {
        seen_ += ch;
        // `"reply"`, optional white space, a colon, white space, a quote.
        if (ch != '"') break;
        size_t end = seen_.size() - 1;  // the value's opening quote
        size_t k = end;
        while (k > 0 && std::isspace(static_cast<unsigned char>(seen_[k - 1]))) --k;
        if (k == 0 || seen_[k - 1] != ':') break;
        --k;
        while (k > 0 && std::isspace(static_cast<unsigned char>(seen_[k - 1]))) --k;
        std::string quoted = "\"" + key_ + "\"";
        if (k >= quoted.size() && seen_.compare(k - quoted.size(), quoted.size(), quoted) == 0)
          state_ = State::kInValue;
        break;
      }
      case State::kInValue:
        if (ch == '\\') {
          state_ = State::kEscape;
        } else if (ch == '"') {
          state_ = State::kDone;
        } else {
          out += ch;
        }
        break;
      case State::kEscape:
        state_ = State::kInValue;
        switch (ch) {
          case 'n':
            out += ' ';
            break;  // spoken text: a line break is a pause
          case 't':
            out += ' ';
            break;
          case 'u':
            state_ = State::kUnicode;
            unicode_.clear();
            break;
          default:
            out += ch;
            break;  // \" \\ \/
        }
        break;
      case State::kUnicode:
        unicode_ += ch;
        if (unicode_.size() == 4) {
          unsigned cp = std::stoul(unicode_, nullptr, 16);
          // UTF-8 of a BMP code point (a surrogate pair's halves are dropped).
          if (cp < 0x80) {
            out += static_cast<char>(cp);
          } else if (cp < 0x800) {
            out += static_cast<char>(0xC0 | (cp >> 6));
            out += static_cast<char>(0x80 | (cp & 0x3F));
          } else if (cp < 0xD800 || cp > 0xDFFF) {
            out += static_cast<char>(0xE0 | (cp >> 12));
            out += static_cast<char>(0x80 | ((cp >> 6) & 0x3F));
            out += static_cast<char>(0x80 | (cp & 0x3F));
          }
          state_ = State::kInValue;
        } else if (!std::isxdigit(static_cast<unsigned char>(ch))) {
          state_ = State::kInValue;  // malformed: the whole-reply parse will say so
        }
        break;
      case State::kDone:
        break;
    }
  }
  return out;
}

}  // namespace scadas
