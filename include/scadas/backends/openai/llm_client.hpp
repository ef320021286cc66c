// LlmClient: one Chat Completions call to an OpenAI-compatible endpoint.
//
// Speaks the protocol of OpenAI (`OPENAI_BASE_URL`, bearer key), Azure OpenAI
// (endpoint + deployment + api-version, `api-key` header) and local servers
// that copy it (llama.cpp server, Ollama, vLLM). Messages, tools and
// response_format are passed as JSON because that is the protocol's own shape.
// Errors come back as Status with the server's own message quoted.
#pragma once

#include <atomic>
#include <functional>
#include <memory>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "scadas/core/function_call.hpp"
#include "scadas/core/status.hpp"

namespace scadas {

struct ChatRequest {
  std::string module;  // "refiner", "vision", ... for logs
  nlohmann::json messages = nlohmann::json::array();
  nlohmann::json tools;            // null: no tools
  nlohmann::json tool_choice;      // null, "auto", "required" or an object
  nlohmann::json response_format;  // null or {"type":"json_schema",...}
  int max_tokens = 300;            // 500 for vision calls
  double temperature = 0;
  std::optional<int> seed = 7;
  // When set (and the config streams), the reply is asked for as
  // server-sent events and each piece of its text is passed here as it
  // arrives; Complete still returns the whole response. A server that
  // answers in one piece is passed its whole text once.
  std::function<void(std::string_view)> on_content = {};
  // When set and true, the call is not wanted any more (the turn answered
  // on board): the exchange is closed and no retry is made.
  std::shared_ptr<const std::atomic<bool>> cancel = {};
  // Per attempt, when shorter than the config's (0: the config's).
  long timeout_ms = 0;
};

struct ChatUsage {
  int prompt_tokens = 0;
  int completion_tokens = 0;
};

struct ChatResponse {
  std::string content;                   // the assistant text ("" when only tool calls)
  std::vector<FunctionCall> tool_calls;  // parsed; arguments decoded from their JSON string
  ChatUsage usage;
  std::string finish_reason;
  int attempts = 1;  // HTTP attempts, retries included
};

struct LlmConfig {
  enum class Kind { kOpenAi, kAzure };
  Kind kind = Kind::kOpenAi;
  std::string base_url = "https://api.openai.com/v1";  // OpenAI-style, /v1 included
  std::string api_key;
  std::string model = "gpt-4o";
  std::string azure_endpoint;  // https://NAME.openai.azure.com
  std::string azure_deployment;
  std::string azure_api_version = "2024-10-21";
  long timeout_ms = 30000;         // per attempt
  int max_retries = 3;             // on 429, 5xx, timeouts and refused connections
  double backoff_initial_s = 0.5;  // doubled each retry unless Retry-After says otherwise
  double backoff_max_s = 20;
  bool structured_output = true;  // send response_format json_schema when asked
  bool send_seed = true;
  // Ask for server-sent events when the request takes pieces (on_content);
  // a server that refuses streaming is asked without, once, and never again.
  bool stream = true;
  // Seam for tests: how the client waits between retries.
  std::function<void(double seconds)> sleep;
};

// What the command line (or its config file) says about the model server;
// a non-empty field wins over the environment variable of the same meaning.
struct LlmSettings {
  std::string model;     // SCADAS_MODEL
  std::string base_url;  // OPENAI_BASE_URL
};

// Reads SCADAS_MODEL, OPENAI_BASE_URL, OPENAI_API_KEY, AZURE_OPENAI_ENDPOINT,
// AZURE_OPENAI_API_KEY, AZURE_OPENAI_DEPLOYMENT, AZURE_OPENAI_API_VERSION
// (Azure is used when its endpoint is set), `given` on top. kInvalidArgument
// when a required value is missing (an API key for api.openai.com, a
// deployment for Azure). Keys come from the environment only.
Result<LlmConfig> LlmConfigFromEnv(const LlmSettings& given = {});

class LlmClient {
 public:
  virtual ~LlmClient() = default;
  // Thread-safe: a vision call may run beside a refiner call.
  virtual Result<ChatResponse> Complete(const ChatRequest& request) = 0;
};

// libcurl-backed client.
std::unique_ptr<LlmClient> MakeHttpLlmClient(LlmConfig config);

// Saves every request/response pair under dir (one JSON file each) while
// passing calls to `inner`.
std::unique_ptr<LlmClient> MakeRecordingLlmClient(std::unique_ptr<LlmClient> inner,
                                                  std::string dir);
// Answers from a directory written by the recording client: a request is
// matched by its content; an unseen request is kNotFound naming the module.
Result<std::unique_ptr<LlmClient>> MakeReplayLlmClient(const std::string& dir);

// Exposed for tests and for the recorder: the URL, headers and JSON body a
// request is sent with, and the parse of a response body.
std::string ChatCompletionsUrl(const LlmConfig& config);
std::vector<std::string> RequestHeaders(const LlmConfig& config);
nlohmann::json BuildRequestBody(const LlmConfig& config, const ChatRequest& request);
Result<ChatResponse> ParseChatResponse(const std::string& body);
// A reply's "usage" object: missing counts are 0; a count that is not a
// whole number from 0 to 2^31-1 is refused by name (a server's 1e84 must not
// reach an int conversion, which would be undefined).
Result<ChatUsage> ChatUsageFromJson(const nlohmann::json& usage);

}  // namespace scadas
