// The server's context size and token counts (see server_context.hpp).
#include "scadas/backends/openai/server_context.hpp"

#include <cstdlib>
#include <nlohmann/json.hpp>
#include <regex>

#include "http_transport.hpp"

namespace scadas {
namespace {

int PositiveInt(const nlohmann::json& j) {
  if (j.is_number_integer() && j.get<long long>() > 0 && j.get<long long>() < 100000000)
    return static_cast<int>(j.get<long long>());
  return 0;
}

}  // namespace

std::string ServerRoot(const LlmConfig& c) {
  std::string base = c.base_url;
  while (!base.empty() && base.back() == '/') base.pop_back();
  if (base.size() >= 3 && base.compare(base.size() - 3, 3, "/v1") == 0)
    base.resize(base.size() - 3);
  return base;
}

ContextSize DiscoverContextSize(const LlmConfig& c, long timeout_ms) {
  if (c.kind != LlmConfig::Kind::kOpenAi) return {};
  const std::string root = ServerRoot(c);
  http::Reply props = http::Exchange(root + "/props", RequestHeaders(c), std::nullopt, timeout_ms);
  if (props.curl == CURLE_OK && props.status == 200) {
    auto j = nlohmann::json::parse(props.body, nullptr, false);
    if (j.is_object()) {
      int n = 0;
      if (j.contains("default_generation_settings") && j["default_generation_settings"].is_object())
        n = PositiveInt(j["default_generation_settings"].value("n_ctx", nlohmann::json()));
      if (n == 0) n = PositiveInt(j.value("n_ctx", nlohmann::json()));
      if (n > 0) return {n, "/props"};
    }
  }
  if (props.curl != CURLE_OK) return {};  // nothing listening: do not ask again
  http::Reply show = http::Exchange(root + "/api/show", RequestHeaders(c),
                                    nlohmann::json({{"model", c.model}}).dump(), timeout_ms);
  if (show.curl == CURLE_OK && show.status == 200) {
    auto j = nlohmann::json::parse(show.body, nullptr, false);
    if (j.is_object()) {
      // num_ctx, when the model's parameters set it, is what Ollama runs
      // with; else its default (4096), whatever the model could take.
      std::smatch m;
      const std::string params = j.value("parameters", "");
      static const std::regex kNumCtx(R"(num_ctx\s+(\d+))");
      if (std::regex_search(params, m, kNumCtx))
        return {std::atoi(m[1].str().c_str()), "/api/show"};
      if (j.contains("model_info")) return {4096, "/api/show"};
    }
  }
  return {};
}

int ContextFromError(const std::string& message) {
  static const std::regex kNctx(R"(n_ctx[ =:]+(\d+))");
  static const std::regex kOpenAi(R"(maximum context length is (\d+))");
  std::smatch m;
  if (std::regex_search(message, m, kNctx)) return std::atoi(m[1].str().c_str());
  if (std::regex_search(message, m, kOpenAi)) return std::atoi(m[1].str().c_str());
  return 0;
}

std::optional<int> ServerTokenCount(const LlmConfig& c, const std::string& text, long timeout_ms) {
  if (c.kind != LlmConfig::Kind::kOpenAi) return std::nullopt;
  http::Reply r = http::Exchange(ServerRoot(c) + "/tokenize", RequestHeaders(c),
                                 nlohmann::json({{"content", text}}).dump(), timeout_ms);
  if (r.curl != CURLE_OK || r.status != 200) return std::nullopt;
  auto j = nlohmann::json::parse(r.body, nullptr, false);
  if (!j.is_object() || !j.contains("tokens") || !j["tokens"].is_array()) return std::nullopt;
  return static_cast<int>(j["tokens"].size());
}

}  // namespace scadas
