// The libcurl Chat Completions client: request building, retries, errors.
#include <spdlog/spdlog.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <mutex>
#include <optional>
#include <thread>

#include "http_transport.hpp"
#include "scadas/backends/openai/llm_client.hpp"
#include "scadas/backends/openai/streaming.hpp"

namespace scadas {
namespace {

std::string Env(const char* name) {
  const char* v = std::getenv(name);
  return v ? v : "";
}

std::string TrimSlash(std::string s) {
  while (!s.empty() && s.back() == '/') s.pop_back();
  return s;
}

bool Retryable(const http::Reply& r) {
  if (r.curl != CURLE_OK) {
    return r.curl == CURLE_OPERATION_TIMEDOUT || r.curl == CURLE_COULDNT_CONNECT ||
           r.curl == CURLE_RECV_ERROR || r.curl == CURLE_SEND_ERROR ||
           r.curl == CURLE_GOT_NOTHING || r.curl == CURLE_PARTIAL_FILE;
  }
  return r.status == 429 || r.status == 500 || r.status == 502 || r.status == 503 ||
         r.status == 504;
}

// "the model server answered HTTP 401: Incorrect API key provided"
std::string ServerError(const http::Reply& r) {
  std::string message;
  auto j = nlohmann::json::parse(r.body, nullptr, false);
  if (!j.is_discarded() && j.is_object() && j.contains("error")) {
    const auto& e = j["error"];
    if (e.is_object() && e.contains("message") && e["message"].is_string()) {
      message = e["message"].get<std::string>();
    } else if (e.is_string()) {
      message = e.get<std::string>();
    }
  }
  // llama.cpp sends {"error": {"code": 500, ...}}, numeric where OpenAI's is
  // a string; a code with no message still says something.
  if (message.empty() && !j.is_discarded() && j.is_object() && j.contains("error") &&
      j["error"].is_object() && j["error"].contains("code")) {
    message = "error code " + j["error"]["code"].dump();
  }
  if (message.empty()) message = r.body.substr(0, 200);
  // llama.cpp's context error carries the sizes beside its message.
  if (!j.is_discarded() && j.is_object() && j.contains("error") && j["error"].is_object()) {
    const auto& e = j["error"];
    if (e.contains("n_ctx") && e["n_ctx"].is_number_integer()) {
      message += " (n_prompt_tokens " + e.value("n_prompt_tokens", nlohmann::json(0)).dump() +
                 ", n_ctx " + e["n_ctx"].dump() + ")";
    }
  }
  return "the model server answered HTTP " + std::to_string(r.status) + ": " + message;
}

bool Mentions(const std::string& text, std::initializer_list<const char*> words) {
  std::string lower = text;
  std::transform(lower.begin(), lower.end(), lower.begin(), ::tolower);
  for (const char* w : words) {
    if (lower.find(w) != std::string::npos) return true;
  }
  return false;
}

// What the request asked for that the server's error says it cannot do:
// "tools" or "images"; nothing when the error is about something else.
std::optional<std::string> Lacks(const ChatRequest& request, const http::Reply& r) {
  std::string error = ServerError(r);
  if (!request.tools.is_null() && Mentions(error, {"tool", "function call", "--jinja"}))
    return "tools";
  bool image = request.messages.dump().find("\"image_url\"") != std::string::npos;
  if (image && Mentions(error, {"image", "multimodal", "vision", "mmproj"})) return "images";
  return std::nullopt;
}

bool Cancelled(const ChatRequest& r) { return r.cancel && r.cancel->load(); }

constexpr double kSleepSliceS = 0.05;

class HttpLlmClient final : public LlmClient {
 public:
  explicit HttpLlmClient(LlmConfig c) : config_(std::move(c)) {
    http::GlobalInit();
    if (!config_.sleep) {
      config_.sleep = [](double s) {
        std::this_thread::sleep_for(std::chrono::duration<double>(s));
      };
    }
  }

  Result<ChatResponse> Complete(const ChatRequest& request) override {
    bool structured = config_.structured_output;
    double backoff = config_.backoff_initial_s;
    for (int attempt = 1;; ++attempt) {
      LlmConfig c = config_;
      c.structured_output = structured;
      c.stream = config_.stream && request.on_content && !stream_refused_;
      SseChatReader reader(request.on_content);
      http::BodyPiece on_body;
      if (c.stream) {
        on_body = [&reader](std::string_view piece, const http::Reply& so_far) {
          if (so_far.status == 200 && so_far.content_type.find("event-stream") != std::string::npos)
            reader.Feed(piece);
        };
      }
      const long timeout_ms = request.timeout_ms > 0
                                  ? std::min(request.timeout_ms, config_.timeout_ms)
                                  : config_.timeout_ms;
      http::Reply r = http::Exchange(ChatCompletionsUrl(c), RequestHeaders(c),
                                     BuildRequestBody(c, request).dump(), timeout_ms, on_body,
                                     request.cancel.get());
      if (Cancelled(request)) {
        return Status::DeadlineExceeded("the turn stopped waiting for the model server");
      }
      if (r.curl == CURLE_OK && r.status == 200) {
        bool streamed = c.stream && r.content_type.find("event-stream") != std::string::npos;
        Result<ChatResponse> parsed = streamed ? reader.Finish() : ParseChatResponse(r.body);
        if (parsed.ok()) parsed->attempts = attempt;
        // A server that ignored "stream": its text in one piece.
        if (parsed.ok() && !streamed && request.on_content && !parsed->content.empty())
          request.on_content(parsed->content);
        return parsed;
      }
      // Pieces already passed on are not passed on again by a retry.
      if (reader.saw_events() && r.curl != CURLE_OK) {
        return Status::Unavailable("the model server's stream broke off: " + r.curl_error);
      }
      // A server that refuses streaming: asked without, this once and after.
      if (r.curl == CURLE_OK && r.status == 400 && c.stream &&
          r.body.find("stream") != std::string::npos) {
        spdlog::warn("{}: server refused streaming; asking for whole replies from now on",
                     request.module);
        stream_refused_ = true;
        continue;
      }
      // A server without json_schema support: say it once, then plain JSON.
      if (r.curl == CURLE_OK && r.status == 400 && structured &&
          !request.response_format.is_null() &&
          r.body.find("response_format") != std::string::npos) {
        spdlog::warn("{}: server refused response_format; falling back to plain JSON",
                     request.module);
        structured = false;
        continue;
      }
      // A server that cannot do what the request needs (tools with a
      // llama-server started without --jinja, images without a projector):
      // not down, not the model's fault; the module answers on board.
      if (r.curl == CURLE_OK && r.status >= 400 && r.status != 429) {
        if (std::optional<std::string> lack = Lacks(request, r)) {
          return Status::Unimplemented("the model server takes no " + *lack + " (" +
                                       ServerError(r) + ")");
        }
      }
      if (!Retryable(r) || attempt > config_.max_retries) {
        if (r.curl != CURLE_OK) {
          std::string what = r.curl == CURLE_OPERATION_TIMEDOUT
                                 ? "timed out after " + std::to_string(timeout_ms) + " ms"
                                 : r.curl_error;
          return Status::Unavailable("cannot reach the model server at " + ChatCompletionsUrl(c) +
                                     ": " + what + " (" + std::to_string(attempt) + " attempts)");
        }
        if (r.status == 429 || r.status >= 500) {
          return Status::Unavailable(ServerError(r) + " (" + std::to_string(attempt) +
                                     " attempts)");
        }
        return Status::InvalidArgument(ServerError(r));
      }
      double wait = r.retry_after_s ? *r.retry_after_s : backoff;
      wait = std::clamp(wait, 0.0, config_.backoff_max_s);
      spdlog::info("{}: retry {} in {:.2f} s ({})", request.module, attempt, wait,
                   r.curl != CURLE_OK ? r.curl_error : "HTTP " + std::to_string(r.status));
      // A call a turn may stop waiting for waits in slices, so it stops then.
      if (!request.cancel) config_.sleep(wait);
      for (double left = request.cancel ? wait : 0; left > 0 && !Cancelled(request);
           left -= kSleepSliceS) {
        config_.sleep(std::min(left, kSleepSliceS));
      }
      if (Cancelled(request)) {
        return Status::DeadlineExceeded("the turn stopped waiting for the model server");
      }
      backoff = std::min(backoff * 2, config_.backoff_max_s);
    }
  }

 private:
  LlmConfig config_;
  std::atomic<bool> stream_refused_{false};
};

}  // namespace

Result<LlmConfig> LlmConfigFromEnv(const LlmSettings& given) {
  LlmConfig c;
  if (std::string m = given.model.empty() ? Env("SCADAS_MODEL") : given.model; !m.empty())
    c.model = m;
  if (std::string endpoint = Env("AZURE_OPENAI_ENDPOINT"); !endpoint.empty()) {
    c.kind = LlmConfig::Kind::kAzure;
    c.azure_endpoint = TrimSlash(endpoint);
    c.api_key = Env("AZURE_OPENAI_API_KEY");
    c.azure_deployment = Env("AZURE_OPENAI_DEPLOYMENT");
    if (std::string v = Env("AZURE_OPENAI_API_VERSION"); !v.empty()) c.azure_api_version = v;
    if (c.azure_deployment.empty()) {
      return Status::InvalidArgument(
          "AZURE_OPENAI_ENDPOINT is set but AZURE_OPENAI_DEPLOYMENT is not");
    }
    if (c.api_key.empty()) {
      return Status::InvalidArgument(
          "AZURE_OPENAI_ENDPOINT is set but AZURE_OPENAI_API_KEY is not");
    }
    return c;
  }
  if (std::string base = given.base_url.empty() ? Env("OPENAI_BASE_URL") : given.base_url;
      !base.empty())
    c.base_url = TrimSlash(base);
  c.api_key = Env("OPENAI_API_KEY");
  // Local servers (llama.cpp, Ollama, vLLM) take no key; the public API does.
  if (c.api_key.empty() && c.base_url.find("api.openai.com") != std::string::npos) {
    return Status::InvalidArgument(
        "the openai backend needs OPENAI_API_KEY (or OPENAI_BASE_URL for a local server)");
  }
  return c;
}

std::string ChatCompletionsUrl(const LlmConfig& c) {
  if (c.kind == LlmConfig::Kind::kAzure) {
    return TrimSlash(c.azure_endpoint) + "/openai/deployments/" + c.azure_deployment +
           "/chat/completions?api-version=" + c.azure_api_version;
  }
  return TrimSlash(c.base_url) + "/chat/completions";
}

std::vector<std::string> RequestHeaders(const LlmConfig& c) {
  std::vector<std::string> h = {"Content-Type: application/json", "Accept: application/json"};
  if (!c.api_key.empty()) {
    h.push_back(c.kind == LlmConfig::Kind::kAzure ? "api-key: " + c.api_key
                                                  : "Authorization: Bearer " + c.api_key);
  }
  return h;
}

nlohmann::json BuildRequestBody(const LlmConfig& c, const ChatRequest& r) {
  nlohmann::json body = {
      {"messages", r.messages}, {"max_tokens", r.max_tokens}, {"temperature", r.temperature}};
  // Azure names the model by its deployment in the URL.
  if (c.kind == LlmConfig::Kind::kOpenAi) body["model"] = c.model;
  if (r.seed && c.send_seed) body["seed"] = *r.seed;
  if (!r.tools.is_null()) {
    body["tools"] = r.tools;
    if (!r.tool_choice.is_null()) body["tool_choice"] = r.tool_choice;
  }
  if (c.stream && r.on_content) {
    body["stream"] = true;
    body["stream_options"] = {{"include_usage", true}};
  }
  if (!r.response_format.is_null()) {
    body["response_format"] =
        c.structured_output ? r.response_format : nlohmann::json{{"type", "json_object"}};
  }
  return body;
}

Result<ChatResponse> ParseChatResponse(const std::string& body) try {
  auto j = nlohmann::json::parse(body, nullptr, false);
  if (j.is_discarded()) {
    return Status::InvalidArgument("the model server sent a reply that is not JSON: " +
                                   body.substr(0, 80));
  }
  if (j.is_object() && j.contains("error") && !j.contains("choices")) {
    // An error sent with HTTP 200 (some proxies and local servers do).
    http::Reply as_error;
    as_error.status = 200;
    as_error.body = body;
    return Status::InvalidArgument(ServerError(as_error));
  }
  if (!j.is_object() || !j.contains("choices") || !j["choices"].is_array() ||
      j["choices"].empty()) {
    return Status::InvalidArgument("the model server's reply has no choices");
  }
  const auto& choice = j["choices"][0];
  if (!choice.is_object() || !choice.contains("message") || !choice["message"].is_object()) {
    return Status::InvalidArgument("the model server's reply has no message");
  }
  const auto& msg = choice["message"];
  ChatResponse out;
  if (msg.contains("content") && msg["content"].is_string())
    out.content = msg["content"].get<std::string>();
  if (choice.contains("finish_reason") && choice["finish_reason"].is_string()) {
    out.finish_reason = choice["finish_reason"].get<std::string>();
  }
  if (msg.contains("tool_calls") && msg["tool_calls"].is_array()) {
    for (const auto& tc : msg["tool_calls"]) {
      if (!tc.is_object() || !tc.contains("function")) {
        return Status::InvalidArgument("the model server sent a tool call without a function");
      }
      Result<FunctionCall> call = FunctionCallFromJson(tc["function"]);
      if (!call.ok())
        return Status::InvalidArgument("the model's tool call: " + call.status().message());
      out.tool_calls.push_back(std::move(*call));
    }
  }
  if (j.contains("usage") && j["usage"].is_object()) {
    Result<ChatUsage> usage = ChatUsageFromJson(j["usage"]);
    if (!usage.ok()) {
      return Status::InvalidArgument("the model server's reply is malformed: " +
                                     usage.status().message());
    }
    out.usage = *usage;
  }
  return out;
} catch (const nlohmann::json::exception& e) {
  // Wrong types inside an otherwise valid reply (e.g. "usage": {"prompt_tokens": null}).
  return Status::InvalidArgument(std::string("the model server's reply is malformed: ") + e.what());
}

Result<ChatUsage> ChatUsageFromJson(const nlohmann::json& usage) {
  auto count = [&usage](const char* key, int* out) -> Status {
    if (!usage.contains(key)) return Status::Ok();
    const nlohmann::json& v = usage[key];
    if (v.is_number_unsigned() && v.get<std::uint64_t>() <= INT32_MAX) {
      *out = static_cast<int>(v.get<std::uint64_t>());
      return Status::Ok();
    }
    if (v.is_number_integer() && v.get<std::int64_t>() >= 0 && v.get<std::int64_t>() <= INT32_MAX) {
      *out = static_cast<int>(v.get<std::int64_t>());
      return Status::Ok();
    }
    return Status::InvalidArgument(std::string("usage.") + key + " is " + v.dump() +
                                   ", not a token count");
  };
  ChatUsage u;
  if (Status s = count("prompt_tokens", &u.prompt_tokens); !s.ok()) return s;
  if (Status s = count("completion_tokens", &u.completion_tokens); !s.ok()) return s;
  return u;
}

std::unique_ptr<LlmClient> MakeHttpLlmClient(LlmConfig config) {
  return std::make_unique<HttpLlmClient>(std::move(config));
}

}  // namespace scadas
