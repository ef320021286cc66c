// Record/replay of model calls: a session against a real model, re-run
// offline as a regression test.
//
// Each call is one file DIR/<module>-<key>-<n>.json holding {"key",
// "occurrence", "module", "request", "response"}; the key is a stable hash
// (FNV-1a) of the request, so replay finds the answer to the same question
// however the calls interleave, and <n> counts the times that very request
// was asked. Nothing in a file depends on when, where or in which order the
// calls ran (vision and the refiner run side by side), so recording the same
// session twice writes the same files, and a recording made on one machine
// replays on a fresh clone. Image data in the saved request is elided (the
// key covers it); recordings stay small enough to commit.
#include <spdlog/spdlog.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <map>
#include <mutex>
#include <sstream>

#include "scadas/backends/openai/llm_client.hpp"
#include "scadas/core/file_bytes.hpp"

namespace scadas {
namespace {

namespace fs = std::filesystem;

std::string RequestKey(const ChatRequest& r) {
  nlohmann::json j = {{"module", r.module},
                      {"messages", r.messages},
                      {"tools", r.tools},
                      {"tool_choice", r.tool_choice},
                      {"response_format", r.response_format},
                      {"max_tokens", r.max_tokens}};
  std::string s = j.dump();
  uint64_t h = 1469598103934665603ull;
  for (unsigned char c : s) {
    h ^= c;
    h *= 1099511628211ull;
  }
  std::ostringstream out;
  out << std::hex << h;
  return out.str();
}

nlohmann::json ResponseJson(const ChatResponse& r) {
  nlohmann::json calls = nlohmann::json::array();
  for (const auto& c : r.tool_calls) calls.push_back(c);
  return {{"content", r.content},
          {"tool_calls", calls},
          {"finish_reason", r.finish_reason},
          {"usage",
           {{"prompt_tokens", r.usage.prompt_tokens},
            {"completion_tokens", r.usage.completion_tokens}}}};
}

Result<ChatResponse> ResponseFromJson(const nlohmann::json& j) {
  if (!j.is_object()) return Status::InvalidArgument("recorded response is not an object");
  ChatResponse r;
  r.content = j.value("content", "");
  r.finish_reason = j.value("finish_reason", "");
  for (const auto& c : j.value("tool_calls", nlohmann::json::array())) {
    Result<FunctionCall> call = FunctionCallFromJson(c);
    if (!call.ok()) return call.status();
    r.tool_calls.push_back(*call);
  }
  Result<ChatUsage> usage = ChatUsageFromJson(j.value("usage", nlohmann::json::object()));
  if (!usage.ok()) return Status::InvalidArgument("recorded response: " + usage.status().message());
  r.usage = *usage;
  return r;
}

// The messages as saved for a reader: a data-URI image becomes its size.
nlohmann::json Readable(nlohmann::json messages) {
  for (auto& m : messages) {
    if (!m.contains("content") || !m["content"].is_array()) continue;
    for (auto& part : m["content"]) {
      if (!part.contains("image_url") || !part["image_url"].contains("url")) continue;
      std::string url = part["image_url"]["url"].get<std::string>();
      size_t comma = url.find(',');
      if (url.rfind("data:", 0) != 0 || comma == std::string::npos) continue;
      part["image_url"]["url"] = url.substr(0, comma + 1) + "<" +
                                 std::to_string(url.size() - comma - 1) +
                                 " characters elided; the key covers them>";
    }
  }
  return messages;
}

class RecordingLlmClient final : public LlmClient {
 public:
  RecordingLlmClient(std::unique_ptr<LlmClient> inner, std::string dir)
      : inner_(std::move(inner)), dir_(std::move(dir)) {
    std::error_code ec;
    fs::create_directories(dir_, ec);
  }

  Result<ChatResponse> Complete(const ChatRequest& request) override {
    Result<ChatResponse> r = inner_->Complete(request);
    if (!r.ok()) return r;  // failures are not answers worth replaying
    std::string key = RequestKey(request);
    std::lock_guard<std::mutex> lock(mu_);
    // Numbered per request, not per call: the same file names whatever order
    // side-by-side calls finish in. A recording already in DIR is added to.
    int n = ++occurrences_[key];
    fs::path p;
    for (;; n = ++occurrences_[key]) {
      p = fs::path(dir_) / (request.module + "-" + key + "-" + std::to_string(n) + ".json");
      std::error_code ec;
      if (!fs::exists(p, ec)) break;
    }
    nlohmann::json j = {{"key", key},
                        {"occurrence", n},
                        {"module", request.module},
                        {"request",
                         {{"messages", Readable(request.messages)},
                          {"tools", request.tools},
                          {"max_tokens", request.max_tokens}}},
                        {"response", ResponseJson(*r)}};
    std::ofstream out(p);
    out << j.dump(1) << "\n";
    if (!out) spdlog::warn("could not write the recording {}", p.string());
    return r;
  }

 private:
  std::unique_ptr<LlmClient> inner_;
  std::string dir_;
  std::mutex mu_;
  std::map<std::string, int> occurrences_;
};

class ReplayLlmClient final : public LlmClient {
 public:
  explicit ReplayLlmClient(std::map<std::string, std::vector<ChatResponse>> answers)
      : answers_(std::move(answers)) {}

  Result<ChatResponse> Complete(const ChatRequest& request) override {
    std::lock_guard<std::mutex> lock(mu_);
    std::string key = RequestKey(request);
    auto it = answers_.find(key);
    if (it == answers_.end()) {
      return Status::NotFound(
          "the recording has no answer to this " + request.module +
          " request (the prompt, history or input changed since it was recorded)");
    }
    // The same request asked again gets the next recorded answer, then the last.
    size_t& used = used_[key];
    const ChatResponse& r = it->second[std::min(used, it->second.size() - 1)];
    ++used;
    // A streamed reply replays as one piece: the sentences cut from it are
    // the same ones, so the session reads the same offline.
    if (request.on_content && !r.content.empty()) request.on_content(r.content);
    return r;
  }

 private:
  std::map<std::string, std::vector<ChatResponse>> answers_;
  std::map<std::string, size_t> used_;
  std::mutex mu_;
};

}  // namespace

std::unique_ptr<LlmClient> MakeRecordingLlmClient(std::unique_ptr<LlmClient> inner,
                                                  std::string dir) {
  return std::make_unique<RecordingLlmClient>(std::move(inner), std::move(dir));
}

Result<std::unique_ptr<LlmClient>> MakeReplayLlmClient(const std::string& dir) {
  std::error_code ec;
  if (!fs::is_directory(dir, ec)) return Status::NotFound("no recording directory: " + dir);
  std::vector<fs::path> files;
  for (const auto& e : fs::directory_iterator(dir, ec)) {
    if (e.path().extension() == ".json") files.push_back(e.path());
  }
  std::sort(files.begin(), files.end());
  // Per key, answers in the order they were asked: by "occurrence", or for
  // recordings older than it (NNNN-module.json) by file name.
  std::map<std::string, std::vector<std::pair<long, ChatResponse>>> asked;
  long index = 0;
  for (const auto& f : files) {
    ++index;
    Result<std::string> text = ReadFileBytes(f.string());
    if (!text.ok()) return text.status();
    auto j = nlohmann::json::parse(*text, nullptr, false);
    if (j.is_discarded() || !j.contains("key") || !j.contains("response")) {
      return Status::InvalidArgument("not a recorded model call: " + f.string());
    }
    Result<ChatResponse> r = ResponseFromJson(j["response"]);
    if (!r.ok()) return Status::InvalidArgument(f.string() + ": " + r.status().message());
    long order = j.contains("occurrence") && j["occurrence"].is_number_integer()
                     ? j["occurrence"].get<long>()
                     : index;
    asked[j["key"].get<std::string>()].emplace_back(order, std::move(*r));
  }
  std::map<std::string, std::vector<ChatResponse>> answers;
  for (auto& [key, list] : asked) {
    std::stable_sort(list.begin(), list.end(),
                     [](const auto& a, const auto& b) { return a.first < b.first; });
    for (auto& [order, r] : list) answers[key].push_back(std::move(r));
  }
  if (answers.empty())
    return Status::NotFound("the recording directory holds no model calls: " + dir);
  return std::unique_ptr<LlmClient>(std::make_unique<ReplayLlmClient>(std::move(answers)));
}

}  // namespace scadas
