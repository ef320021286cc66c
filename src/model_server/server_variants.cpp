#include "scadas/model_server/server_variants.hpp"

#include <algorithm>
#include <cctype>
#include <optional>

namespace scadas::testing {
namespace {

const std::vector<std::string> kNames = {
    "full",     "no-tools", "ignores-format", "no-images", "no-streaming",
    "no-usage", "slow",     "never",          "nonsense",  "context-2048"};

// A weak model's answers: well-formed, and no use to the driver.
std::optional<CannedReply> Nonsense(const std::string& module) {
  if (module == "refiner") return TextReply(R"({"intent":"unknown","slots":{},"refined":"?"})");
  if (module == "responder") return TextReply(R"({"reply":"It's a spect.","proposal":null})");
  if (module == "actuator") return TextReply(R"({"reply":"It's a spect."})");
  return TextReply(R"({"weather":"spect","confidence":2})");
}

// llama.cpp's answer to a prompt beyond its context.
CannedReply ContextError(int prompt_tokens) {
  nlohmann::json j = {{"error",
                       {{"code", 400},
                        {"message",
                         "the request exceeds the available context size, try "
                         "increasing it"},
                        {"type", "exceed_context_size_error"},
                        {"n_prompt_tokens", prompt_tokens},
                        {"n_ctx", kSmallContextTokens}}}};
  return {400, j.dump(), {}, 0, false, {}};
}

// llama.cpp's /props and /tokenize (GET and POST at the root, not /v1).
std::optional<CannedReply> LlamaCppEndpoints(const ReceivedRequest& req) {
  if (req.target == "/props") {
    nlohmann::json j = {{"default_generation_settings", {{"n_ctx", kSmallContextTokens}}},
                        {"total_slots", 1}};
    return CannedReply{200, j.dump(), {}, 0, false, {}};
  }
  if (req.target == "/tokenize" && req.method == "POST") {
    nlohmann::json body = req.Json();
    std::string content = body.is_object() ? body.value("content", "") : "";
    nlohmann::json tokens = nlohmann::json::array();
    for (int i = 0, n = SmallVocabTokens(content); i < n; ++i) tokens.push_back(i % 512);
    return CannedReply{200, nlohmann::json({{"tokens", tokens}}).dump(), {}, 0, false, {}};
  }
  return std::nullopt;
}

// llama.cpp's error shape: the code is a number, not OpenAI's string.
CannedReply LlamaCppError(const std::string& message) {
  nlohmann::json j = {{"error", {{"code", 500}, {"message", message}, {"type", "server_error"}}}};
  return {500, j.dump(), {}, 0, false, {}};
}

bool HasImage(const nlohmann::json& body) {
  return body["messages"].dump().find("\"image_url\"") != std::string::npos;
}

// A request the agent built (its prompts carry these), not one of the
// doctor's probes.
bool FromTheAgent(const nlohmann::json& body) {
  const auto& first = body["messages"][0];
  if (!first.contains("content") || !first["content"].is_string()) return false;
  std::string system = first["content"].get<std::string>();
  return system.find("<data>") != std::string::npos ||
         system.find("request refiner") != std::string::npos ||
         system.find("scene analyser") != std::string::npos;
}

CannedReply ProbeAnswer(const nlohmann::json& body) {
  if (body.contains("tools")) return ToolCallReply("set_speed", {{"speed", 30}});
  if (body.contains("response_format")) return TextReply(R"({"answer":"yes"})", 20, 5);
  if (HasImage(body)) return TextReply("White.", 90, 2);
  return TextReply("OK", 12, 1);
}

std::string ContentOf(const CannedReply& r) {
  auto j = nlohmann::json::parse(r.body, nullptr, false);
  if (j.is_discarded() || !j.contains("choices")) return "";
  const auto& m = j["choices"][0]["message"];
  return m.contains("content") && m["content"].is_string() ? m["content"].get<std::string>() : "";
}

// One server-sent event of a streamed chat completion: a chunk with `delta`
// and `finish` ("stop", or null while it streams).
std::string SseChunk(const char* id, const nlohmann::json& delta, const nlohmann::json& finish) {
  nlohmann::json chunk = {
      {"id", id},
      {"object", "chat.completion.chunk"},
      {"choices", {{{"index", 0}, {"delta", delta}, {"finish_reason", finish}}}}};
  return "data: " + chunk.dump() + "\n\n";
}

}  // namespace

std::vector<std::string> ServerVariantNames() { return kNames; }

// A 512-token vocabulary is letters and their commonest pairs: about 1.5
// characters a token, where o200k's words make about 4.
int SmallVocabTokens(const std::string& text) {
  return static_cast<int>((text.size() * 2 + 2) / 3);
}

int SmallVocabPromptTokens(const nlohmann::json& body) {
  int n = 0;
  for (const auto& m : body["messages"]) {
    n += 4;
    if (!m.contains("content")) continue;
    if (m["content"].is_string()) n += SmallVocabTokens(m["content"].get<std::string>());
    if (m["content"].is_array()) {
      for (const auto& part : m["content"]) {
        if (part.value("type", "") == "text") n += SmallVocabTokens(part.value("text", ""));
        if (part.value("type", "") == "image_url") n += 256;
      }
    }
  }
  if (body.contains("tools")) n += SmallVocabTokens(body["tools"].dump());
  return n;
}

Result<ServerVariant> ParseServerVariant(const std::string& name) {
  for (size_t i = 0; i < kNames.size(); ++i) {
    if (kNames[i] == name) return static_cast<ServerVariant>(i);
  }
  std::string all;
  for (const auto& n : kNames) all += (all.empty() ? "" : ", ") + n;
  return Status::InvalidArgument("unknown test server '" + name + "' (one of: " + all + ")");
}

std::string SseBody(const std::string& content, const nlohmann::json& usage,
                    size_t chars_per_chunk) {
  auto event = [](const nlohmann::json& delta, const nlohmann::json& finish) {
    return SseChunk("chatcmpl-test", delta, finish);
  };
  std::string out = event({{"role", "assistant"}, {"content", ""}}, nullptr);
  for (size_t i = 0; i < content.size(); i += chars_per_chunk) {
    out += event({{"content", content.substr(i, chars_per_chunk)}}, nullptr);
  }
  out += event(nlohmann::json::object(), "stop");
  if (!usage.is_null()) {
    nlohmann::json last = {{"id", "chatcmpl-test"},
                           {"object", "chat.completion.chunk"},
                           {"choices", nlohmann::json::array()},
                           {"usage", usage}};
    out += "data: " + last.dump() + "\n\n";
  }
  return out + "data: [DONE]\n\n";
}

ChatTestServer::Handler VariantHandler(ServerVariant v, std::shared_ptr<ScriptedChatModel> model) {
  return [v, model](const ReceivedRequest& req) -> CannedReply {
    if (v == ServerVariant::kContext2048) {
      if (std::optional<CannedReply> r = LlamaCppEndpoints(req)) return *r;
    }
    if (req.method == "GET") {
      if (req.target.find("/models") == std::string::npos) return NotFoundReply();
      std::string id = v == ServerVariant::kFull ? "gpt-4o" : "qwen2.5-3b-instruct-q4_k_m.gguf";
      nlohmann::json j = {{"object", "list"},
                          {"data", {{{"id", id}, {"object", "model"}, {"owned_by", "test"}}}}};
      return {200, j.dump(), {}, 0, false, {}};
    }
    std::optional<nlohmann::json> chat = ChatRequestBody(req);
    if (!chat) return ErrorReply(400, "messages is required");
    const nlohmann::json& body = *chat;
    if (v == ServerVariant::kNoTools && body.contains("tools"))
      return LlamaCppError("tools param requires --jinja flag");
    if (v == ServerVariant::kNoImages && HasImage(body)) {
      return LlamaCppError(
          "image input is not supported - hint: if this is unexpected, you may need to provide "
          "the mmproj");
    }
    const bool agent = FromTheAgent(body);
    int small_prompt = 0;
    if (v == ServerVariant::kContext2048) {
      small_prompt = SmallVocabPromptTokens(body);
      if (small_prompt >= kSmallContextTokens) return ContextError(small_prompt);
    }
    CannedReply reply = agent ? (*model)(req) : ProbeAnswer(body);
    if (agent && v == ServerVariant::kNonsense) reply = *Nonsense(ModuleOf(body));
    if (agent && v == ServerVariant::kSlow) reply.delay_s = kSlowAnswerS;
    if (agent && v == ServerVariant::kNever) reply.delay_s = -1;
    if (v == ServerVariant::kIgnoresFormat && body.contains("response_format")) {
      reply =
          TextReply("Sure! I think that's fine, let me know if you need anything else.", 50, 14);
    }
    nlohmann::json j = nlohmann::json::parse(reply.body, nullptr, false);
    if (v == ServerVariant::kNoUsage && j.is_object()) {
      j.erase("usage");
      reply.body = j.dump();
    }
    if (v == ServerVariant::kContext2048 && j.is_object() && j.contains("usage")) {
      j["usage"]["prompt_tokens"] = small_prompt;
      reply.body = j.dump();
    }
    bool stream = body.value("stream", false) && v != ServerVariant::kNoStreaming;
    if (stream && reply.status == 200 && j.is_object()) {
      reply.body = SseBody(ContentOf(reply), j.value("usage", nlohmann::json()));
      reply.headers.push_back({"Content-Type", "text/event-stream"});
    }
    return reply;
  };
}

std::vector<std::string> TokenPieces(const std::string& text) {
  // Three kinds of piece: a word (letters, or up to three digits, with the
  // space before it), a run of punctuation (`{"`, `":"`), white space.
  enum Kind { kWord, kDigits, kPunct, kSpace };
  auto kind = [](unsigned char c) {
    if (std::isdigit(c)) return kDigits;
    if (std::isalpha(c) || c >= 0x80) return kWord;
    if (std::isspace(c)) return kSpace;
    return kPunct;
  };
  std::vector<std::string> out;
  std::string cur;
  Kind cur_kind = kSpace;
  for (char ch : text) {
    Kind k = kind(static_cast<unsigned char>(ch));
    bool joins = !cur.empty() && ((k == cur_kind && k != kDigits) ||
                                  (k == kDigits && cur_kind == kDigits && cur.size() < 3) ||
                                  (cur == " " && (k == kWord || k == kDigits)));
    if (!cur.empty() && !joins) {
      out.push_back(cur);
      cur.clear();
    }
    if (cur == " " || cur.empty()) cur_kind = k;
    cur += ch;
  }
  if (!cur.empty()) out.push_back(cur);
  return out;
}

ChatTestServer::Handler PacedHandler(std::shared_ptr<ScriptedChatModel> model, Pace pace) {
  return [model, pace](const ReceivedRequest& req) -> CannedReply {
    nlohmann::json body = req.Json();
    CannedReply reply = (*model)(req);
    nlohmann::json j = nlohmann::json::parse(reply.body, nullptr, false);
    if (reply.status != 200 || j.is_discarded()) return reply;
    std::string content = ContentOf(reply);
    std::vector<std::string> tokens = TokenPieces(content);
    int completion = j.contains("usage") ? j["usage"].value("completion_tokens", 0) : 0;
    int n = std::max<int>(1, content.empty() ? completion : static_cast<int>(tokens.size()));
    double step = 1.0 / pace.tokens_per_s;
    if (!body.value("stream", false) || content.empty()) {
      reply.delay_s = pace.first_token_s + (n - 1) * step;
      return reply;
    }
    auto event = [](const nlohmann::json& delta, const nlohmann::json& finish) {
      return SseChunk("chatcmpl-paced", delta, finish);
    };
    CannedReply paced;
    paced.headers.push_back({"Content-Type", "text/event-stream"});
    for (size_t i = 0; i < tokens.size(); ++i) {
      std::string piece = event({{"content", tokens[i]}}, nullptr);
      if (i == 0) piece = event({{"role", "assistant"}, {"content", ""}}, nullptr) + piece;
      paced.paced.emplace_back(i == 0 ? pace.first_token_s : step, piece);
    }
    nlohmann::json last = {{"id", "chatcmpl-paced"},
                           {"object", "chat.completion.chunk"},
                           {"choices", nlohmann::json::array()},
                           {"usage", j.value("usage", nlohmann::json::object())}};
    paced.paced.emplace_back(0, event(nlohmann::json::object(), "stop") + "data: " + last.dump() +
                                    "\n\ndata: [DONE]\n\n");
    return paced;
  };
}

}  // namespace scadas::testing
