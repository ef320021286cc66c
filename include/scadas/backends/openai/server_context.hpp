// The model server's context size and token counting, so that a prompt fits
// the server: llama.cpp's /props (n_ctx) and /tokenize, Ollama's /api/show
// (num_ctx), the number in a context-length error, or a setting.
#pragma once

#include <optional>
#include <string>

#include "scadas/backends/openai/llm_client.hpp"

namespace scadas {

struct ContextSize {
  int tokens = 0;      // 0: not known
  std::string source;  // "/props", "/api/show", "error", "setting"
};

// Asks llama.cpp's /props, then Ollama's /api/show for config.model, each
// within `timeout_ms`; {0, ""} when neither answers (OpenAI, Azure: their
// limits are far above these prompts).
ContextSize DiscoverContextSize(const LlmConfig& config, long timeout_ms = 2000);

// The context size a server's context-length error names: llama.cpp's
// "n_ctx 2048" (as ServerError quotes it), OpenAI's "maximum context length
// is 8192 tokens"; 0 when the message names none.
int ContextFromError(const std::string& message);

// The server's own count of `text` (llama.cpp's POST /tokenize), nullopt
// when it has no such endpoint.
std::optional<int> ServerTokenCount(const LlmConfig& config, const std::string& text,
                                    long timeout_ms = 2000);

// The server's root (the base URL without its /v1).
std::string ServerRoot(const LlmConfig& config);

}  // namespace scadas
