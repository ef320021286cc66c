// Chat Completions test servers that differ from OpenAI the way real local
// servers do (llama.cpp's llama-server, Ollama): the scripted model behind
// them, and one difference each. `scadas doctor --test-server VARIANT` and
// the tests probe them.
//   full            everything: tools, json_schema, images, streaming, usage
//   no-tools        refuses a request with tools (HTTP 500, numeric error
//                   code: llama-server started without --jinja)
//   ignores-format  ignores response_format and answers in prose
//   no-images       refuses image input (HTTP 500: no multimodal projector)
//   no-streaming    ignores "stream": true and answers in one piece
//   no-usage        sends no "usage"
//   slow            answers the agent's requests well, after kSlowAnswerS
//   never           takes the agent's requests and never answers them
//   nonsense        answers the agent's requests with well-formed, useless
//                   JSON (a weak model: the refiner "unknown", the responder
//                   "It's a spect.")
//   context-2048    llama.cpp with a 2,048-token context and a small
//                   vocabulary (about 1.5 characters a token): /props gives
//                   n_ctx, /tokenize counts, and a prompt beyond the context
//                   is HTTP 400 "exceeds the available context size"
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "scadas/core/status.hpp"
#include "scadas/model_server/chat_test_server.hpp"
#include "scadas/model_server/scripted_chat_model.hpp"

namespace scadas::testing {

enum class ServerVariant {
  kFull,
  kNoTools,
  kIgnoresFormat,
  kNoImages,
  kNoStreaming,
  kNoUsage,
  kSlow,
  kNever,
  kNonsense,
  kContext2048,
};

constexpr double kSlowAnswerS = 5.0;
constexpr int kSmallContextTokens = 2048;

// The context-2048 server's tokenizer: about 1.5 characters a token.
int SmallVocabTokens(const std::string& text);
// What it counts for a request: each message's text plus 4 for its template.
int SmallVocabPromptTokens(const nlohmann::json& body);

std::vector<std::string> ServerVariantNames();
Result<ServerVariant> ParseServerVariant(const std::string& name);

// The handler for a ChatTestServer: `model` answers the agent's requests,
// the variant changes what the server accepts and how it answers. The
// doctor's own probes (no agent prompt) get short generic answers.
ChatTestServer::Handler VariantHandler(ServerVariant variant,
                                       std::shared_ptr<ScriptedChatModel> model);

// A reply as server-sent events, the way OpenAI streams it: the content
// in chunks of about `chars_per_chunk`, the finish reason, then usage (when
// `usage` is set) and [DONE].
std::string SseBody(const std::string& content, const nlohmann::json& usage,
                    size_t chars_per_chunk = 4);

// A model at a given pace: the first token after `first_token_s`, then
// `tokens_per_s` (the paper's figures: 0.5 s, then 30 tokens/s). A streamed
// request gets its reply as server-sent events, one token a chunk, each at
// its time; a whole reply comes when its last token would have.
struct Pace {
  double first_token_s = 0.5;
  double tokens_per_s = 30;
};
ChatTestServer::Handler PacedHandler(std::shared_ptr<ScriptedChatModel> model, Pace pace);

// Text cut into tokens the way o200k's pre-tokeniser cuts words (a leading
// space joined to a word, punctuation on its own): the pieces a model streams.
std::vector<std::string> TokenPieces(const std::string& text);

}  // namespace scadas::testing
