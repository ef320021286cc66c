#include "scadas/backends/openai/prompt_builder.hpp"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <nlohmann/json.hpp>

namespace scadas {
namespace {

constexpr int kTokensPerMessage = 3;
constexpr int kReplyPriming = 3;
constexpr int kLowDetailImageTokens = 85;
constexpr int kHighDetailImageTokens = 765;  // 640x360 at high detail: 4 tiles + base
constexpr int kSummaryReserve = 60;          // room kept for the summary line

bool IsLetter(unsigned char c) { return std::isalpha(c) || c >= 0x80; }

}  // namespace

int TokenCounter::CountText(std::string_view s) const {
  int tokens = 0;
  size_t i = 0;
  while (i < s.size()) {
    unsigned char c = static_cast<unsigned char>(s[i]);
    size_t start = i;
    if (c == ' ' && i + 1 < s.size() && IsLetter(static_cast<unsigned char>(s[i + 1]))) ++i;
    c = static_cast<unsigned char>(s[i]);
    if (IsLetter(c)) {
      while (i < s.size() && IsLetter(static_cast<unsigned char>(s[i]))) ++i;
      size_t len = i - start;
      // Common words are one token; long or rare ones split into ~7-letter pieces.
      tokens += len <= 9 ? 1 : static_cast<int>((len + 6) / 7);
    } else if (std::isdigit(c)) {
      while (i < s.size() && std::isdigit(static_cast<unsigned char>(s[i]))) ++i;
      tokens += static_cast<int>((i - start + 2) / 3);
    } else if (c == '\n' || c == '\r') {
      while (i < s.size() && (s[i] == '\n' || s[i] == '\r')) ++i;
      tokens += 1;
    } else if (c == ' ' || c == '\t') {
      while (i < s.size() && (s[i] == ' ' || s[i] == '\t')) ++i;
      // A single space before a non-word is merged into what follows.
      if (i - start > 1) tokens += 1;
    } else {
      while (i < s.size()) {
        unsigned char d = static_cast<unsigned char>(s[i]);
        if (IsLetter(d) || std::isdigit(d) || std::isspace(d)) break;
        ++i;
      }
      tokens += static_cast<int>((i - start + 1) / 2);
    }
  }
  return tokens;
}

int TokenCounter::CountMessages(const nlohmann::json& messages) const {
  int tokens = kReplyPriming;
  for (const auto& m : messages) {
    tokens += kTokensPerMessage;
    if (m.contains("role") && m["role"].is_string())
      tokens += CountText(m["role"].get<std::string>());
    if (!m.contains("content")) continue;
    const auto& content = m["content"];
    if (content.is_string()) {
      tokens += CountText(content.get<std::string>());
    } else if (content.is_array()) {
      for (const auto& part : content) {
        if (part.value("type", "") == "text") tokens += CountText(part.value("text", ""));
        if (part.value("type", "") == "image_url") {
          bool low =
              part.contains("image_url") && part["image_url"].value("detail", "auto") == "low";
          tokens += low ? kLowDetailImageTokens : kHighDetailImageTokens;
        }
      }
    }
  }
  return tokens;
}

int TokenCounter::CountTools(const nlohmann::json& tools) const {
  if (!tools.is_array() || tools.empty()) return 0;
  // OpenAI renders tools as a TypeScript-like namespace; this follows its shape.
  int tokens = 12;
  for (const auto& t : tools) {
    const auto& f = t.value("function", nlohmann::json::object());
    tokens += 7 + CountText(f.value("name", "")) + CountText(f.value("description", ""));
    const auto params = f.value("parameters", nlohmann::json::object());
    const auto properties = params.value("properties", nlohmann::json::object());
    for (const auto& [name, p] : properties.items()) {
      tokens += 3 + CountText(name) + CountText(p.value("type", "")) +
                CountText(p.value("description", ""));
      const auto values = p.value("enum", nlohmann::json::array());
      for (const auto& e : values) {
        tokens += 1 + CountText(e.is_string() ? e.get<std::string>() : e.dump());
      }
    }
  }
  return tokens;
}

int TokenCounter::Estimate(const nlohmann::json& messages, const nlohmann::json& tools) const {
  return static_cast<int>(std::lround((CountMessages(messages) + CountTools(tools)) * correction_));
}

void TokenCounter::Reconcile(int estimated, int reported) {
  if (estimated <= 0 || reported <= 0) return;
  double raw = estimated / correction_;
  double ratio = reported / raw;
  // Smooth: one odd reply (a cached prompt, a server quirk) moves it a little.
  correction_ = 0.7 * correction_ + 0.3 * ratio;
}

void TokenCounter::Rescale(int estimated, int reported) {
  if (estimated <= 0 || reported <= 0) return;
  correction_ = reported / (estimated / correction_);
}

int PromptBudget::ForModule(const std::string& module) const {
  if (module == "refiner") return refiner;
  if (module == "vision") return vision;
  if (module == "actuator") return actuator;
  return responder;
}

std::string SummariseTurns(const std::vector<ConversationTurn>& turns) {
  if (turns.empty()) return "";
  std::string actions;
  int shown = 0;
  // The newest decisions matter most; keep the summary a line long.
  for (auto it = turns.rbegin(); it != turns.rend() && shown < 4; ++it) {
    if (it->action.empty()) continue;
    if (!actions.empty()) actions += "; ";
    actions += it->action;
    ++shown;
  }
  std::string s =
      "Earlier in this drive (" + std::to_string(turns.size()) + " turns, oldest not shown)";
  if (!actions.empty()) s += ": " + actions;
  return s + ".";
}

nlohmann::json PromptBuilder::Build(const std::string& module, const std::string& system,
                                    const std::vector<ConversationTurn>& history,
                                    const nlohmann::json& user, const nlohmann::json& tools,
                                    PromptStats* stats, int limit) const {
  using nlohmann::json;
  json head = json::array({{{"role", "system"}, {"content", system}}});
  json tail = json::array({{{"role", "user"}, {"content", user}}});
  auto pair_of = [](const ConversationTurn& t) {
    return json::array(
        {{{"role", "user"}, {"content", t.driver}}, {{"role", "assistant"}, {"content", t.agent}}});
  };
  std::vector<json> kept;  // newest first
  size_t verbatim = 0;
  if (mode_ == HistoryMode::kUnbounded) {
    verbatim = history.size();
  } else {
    int budget = budget_.ForModule(module);
    if (limit > 0) budget = std::min(budget, limit);
    int used = counter_->CountMessages(head) + counter_->CountMessages(tail) +
               counter_->CountTools(tools) - kReplyPriming;
    int room = budget - used - kSummaryReserve;
    for (auto it = history.rbegin(); it != history.rend(); ++it) {
      int cost = counter_->CountMessages(pair_of(*it)) - kReplyPriming;
      if (cost > room) break;
      room -= cost;
      ++verbatim;
    }
  }
  json messages = head;
  size_t older = history.size() - verbatim;
  PromptStats s;
  if (older > 0) {
    std::vector<ConversationTurn> folded(history.begin(),
                                         history.begin() + static_cast<long>(older));
    messages.push_back({{"role", "system"}, {"content", SummariseTurns(folded)}});
    s.turns_summarised = static_cast<int>(older);
  }
  for (size_t i = older; i < history.size(); ++i) {
    for (auto& m : pair_of(history[i])) messages.push_back(m);
  }
  for (auto& m : tail) messages.push_back(m);
  s.turns_verbatim = static_cast<int>(verbatim);
  s.estimated_tokens = counter_->Estimate(messages, tools);
  if (stats) *stats = s;
  return messages;
}

}  // namespace scadas
