// `scadas doctor`'s probe: one small request per capability the agent uses.
#include "scadas/backends/openai/server_probe.hpp"

#include <algorithm>
#include <cmath>
#include <nlohmann/json.hpp>
#include <sstream>

#include "http_transport.hpp"
#include "scadas/core/adas_functions.hpp"

namespace scadas {
namespace {

// A 1x1 white PNG: the smallest image a vision model can be sent.
constexpr const char* kTinyPng =
    "iVBORw0KGgoAAAANSUhEUgAAAAEAAAABCAIAAACQd1PeAAAADElEQVR4nGP4//8/AAX+Av4N70a4AAAAAElFTkSuQmCC";

std::string Excerpt(const http::Reply& r) {
  auto j = nlohmann::json::parse(r.body, nullptr, false);
  std::string message;
  if (!j.is_discarded() && j.is_object() && j.contains("error")) {
    const auto& e = j["error"];
    if (e.is_string()) message = e.get<std::string>();
    if (e.is_object() && e.contains("message") && e["message"].is_string())
      message = e["message"].get<std::string>();
  }
  if (message.empty()) message = r.body.substr(0, 120);
  return message;
}

std::string Failure(const http::Reply& r) {
  if (r.curl != CURLE_OK) return r.curl_error;
  return "HTTP " + std::to_string(r.status) + ": " + Excerpt(r);
}

struct Prober {
  LlmConfig config;

  http::Reply Post(const nlohmann::json& body) const {
    return http::Exchange(ChatCompletionsUrl(config), RequestHeaders(config), body.dump(),
                          config.timeout_ms);
  }
  nlohmann::json Body(const std::string& user, int max_tokens = 16) const {
    ChatRequest r;
    r.module = "doctor";
    r.max_tokens = max_tokens;
    r.messages = nlohmann::json::array({{{"role", "user"}, {"content", user}}});
    return BuildRequestBody(config, r);
  }
};

ProbeCheck Check(std::string name, bool ok, std::string seen, std::string agent_does) {
  return {std::move(name), ok, std::move(seen), std::move(agent_does)};
}

ProbeCheck ProbeTools(const Prober& p) {
  nlohmann::json body = p.Body("Set the cruise control speed to 30 mph.", 60);
  body["messages"].insert(
      body["messages"].begin(),
      {{"role", "system"}, {"content", "Call the function that does what the driver asks."}});
  body["tools"] = AdasToolSchemas();
  body["tool_choice"] = "auto";
  http::Reply r = p.Post(body);
  const char* local = "the actuator decides on board (the local rules), said once";
  if (r.curl != CURLE_OK || r.status != 200)
    return Check("tools", false, "refused: " + Failure(r), local);
  Result<ChatResponse> c = ParseChatResponse(r.body);
  if (!c.ok()) return Check("tools", false, c.status().message(), local);
  if (c->tool_calls.empty()) {
    return Check("tools", false, "answered without a tool call",
                 "a turn whose call is missing is decided by the local rules");
  }
  return Check("tools", true,
               "called " + c->tool_calls[0].name + " " + c->tool_calls[0].arguments.dump(),
               "the actuator's calls come from the model, checked against the local rules");
}

ProbeCheck ProbeJsonSchema(const Prober& p) {
  nlohmann::json body = p.Body("Is the sky blue on a clear day? Answer in JSON.", 40);
  body["response_format"] = {
      {"type", "json_schema"},
      {"json_schema",
       {{"name", "probe"},
        {"schema",
         {{"type", "object"},
          {"properties", {{"answer", {{"type", "string"}, {"enum", {"yes", "no"}}}}}},
          {"required", {"answer"}}}}}}};
  http::Reply r = p.Post(body);
  if (r.curl != CURLE_OK || r.status != 200) {
    return Check("json_schema", false, "refused: " + Failure(r),
                 "asks for plain JSON (json_object) instead and checks every reply");
  }
  Result<ChatResponse> c = ParseChatResponse(r.body);
  auto j = c.ok() ? nlohmann::json::parse(c->content, nullptr, false) : nlohmann::json();
  bool fits = j.is_object() && j.contains("answer") && j["answer"].is_string() &&
              (j["answer"] == "yes" || j["answer"] == "no");
  if (!fits) {
    std::string said = c.ok() ? c->content.substr(0, 60) : c.status().message();
    return Check("json_schema", false, "ignored: replied " + nlohmann::json(said).dump(),
                 "reads the JSON out of the text; a reply that does not fit is answered on board");
  }
  return Check("json_schema", true, "replied " + j.dump(), "structured replies, still checked");
}

ProbeCheck ProbeImages(const Prober& p) {
  nlohmann::json body = p.Body("", 16);
  body["messages"][0]["content"] = nlohmann::json::array(
      {{{"type", "text"}, {"text", "What colour is this image? One word."}},
       {{"type", "image_url"},
        {"image_url",
         {{"url", std::string("data:image/png;base64,") + kTinyPng}, {"detail", "low"}}}}});
  http::Reply r = p.Post(body);
  const char* local = "vision falls back to the local analyser, said once";
  if (r.curl != CURLE_OK || r.status != 200)
    return Check("images", false, "refused: " + Failure(r), local);
  Result<ChatResponse> c = ParseChatResponse(r.body);
  if (!c.ok()) return Check("images", false, c.status().message(), local);
  return Check("images", true, "replied " + nlohmann::json(c->content.substr(0, 40)).dump(),
               "camera frames go to the model");
}

ProbeCheck ProbeStreaming(const Prober& p) {
  nlohmann::json body = p.Body("Say hello in five words.", 20);
  body["stream"] = true;
  body["stream_options"] = {{"include_usage", true}};
  http::Reply r = p.Post(body);
  const char* whole = "asks without streaming: whole replies";
  if (r.curl != CURLE_OK || r.status != 200)
    return Check("streaming", false, "refused: " + Failure(r), whole);
  bool sse = r.content_type.find("text/event-stream") != std::string::npos ||
             r.body.rfind("data:", 0) == 0;
  if (!sse)
    return Check("streaming", false, "answered in one piece (" + r.content_type + ")", whole);
  bool done = r.body.find("data: [DONE]") != std::string::npos;
  bool usage = r.body.find("\"usage\":{") != std::string::npos ||
               r.body.find("\"usage\": {") != std::string::npos;
  return Check("streaming", true,
               std::string("server-sent events") + (done ? ", [DONE]" : ", no [DONE]") +
                   (usage ? ", usage in the last chunk" : ", no usage"),
               "streams the reply, sentence by sentence once the guard clears each");
}

}  // namespace

bool ProbeReport::usable() const {
  for (const ProbeCheck& c : checks) {
    if ((c.name == "reachable" || c.name == "chat") && !c.ok) return false;
  }
  return !checks.empty();
}

ProbeReport ProbeServer(const LlmConfig& config) {
  Prober p{config};
  ProbeReport out;
  out.url = ChatCompletionsUrl(config);
  const char* on_board = "every turn is answered on board";

  // Reachable, and what it serves.
  if (config.kind == LlmConfig::Kind::kOpenAi) {
    std::string base = config.base_url;
    while (!base.empty() && base.back() == '/') base.pop_back();
    http::Reply m =
        http::Exchange(base + "/models", RequestHeaders(config), std::nullopt, config.timeout_ms);
    if (m.curl != CURLE_OK) {
      out.checks.push_back(Check("reachable", false, m.curl_error, on_board));
      return out;
    }
    out.checks.push_back(Check(
        "reachable", true, "HTTP " + std::to_string(m.status) + " from /models", "talks to it"));
    auto j = nlohmann::json::parse(m.body, nullptr, false);
    if (m.status == 200 && j.is_object() && j.contains("data") && j["data"].is_array()) {
      for (const auto& d : j["data"]) {
        if (d.is_object() && d.contains("id") && d["id"].is_string()) out.models.push_back(d["id"]);
      }
    }
    bool named = false;
    for (const auto& id : out.models) named |= id == config.model;
    std::string list;
    for (size_t i = 0; i < out.models.size() && i < 4; ++i) list += (i ? ", " : "") + out.models[i];
    if (out.models.empty()) {
      out.checks.push_back(Check("models", false, "/models lists none (" + Failure(m) + ")",
                                 "asks for --model " + config.model + " anyway"));
    } else {
      out.checks.push_back(Check(
          "models", true, std::to_string(out.models.size()) + " listed: " + list,
          named ? "uses " + config.model
                : "asks for " + config.model +
                      " (not listed; a single-model server such as llama-server answers anyway)"));
    }
  }

  // A plain chat request: the round trip, and whether usage comes back.
  http::Reply r = p.Post(p.Body("Reply with the word OK.", 8));
  out.round_trip_ms = std::round(r.seconds * 1000 * 10) / 10;
  if (r.curl != CURLE_OK) {
    out.checks.push_back(Check("reachable", false, r.curl_error, on_board));
    return out;
  }
  Result<ChatResponse> chat = r.status == 200
                                  ? ParseChatResponse(r.body)
                                  : Result<ChatResponse>(Status::InvalidArgument(Failure(r)));
  if (!chat.ok()) {
    out.checks.push_back(Check("chat", false, chat.status().message(), on_board));
    return out;
  }
  out.checks.push_back(Check("chat", true,
                             "replied " + nlohmann::json(chat->content.substr(0, 30)).dump() +
                                 " in " + std::to_string(std::lround(out.round_trip_ms)) + " ms",
                             "sends each module's prompt"));
  bool usage = chat->usage.prompt_tokens > 0 || chat->usage.completion_tokens > 0;
  out.checks.push_back(Check("usage", usage,
                             usage ? "token counts reported" : "no usage in the reply",
                             usage ? "reads the server's counts"
                                   : "counts tokens itself (the prompt builder's estimate)"));
  out.checks.push_back(ProbeTools(p));
  out.checks.push_back(ProbeJsonSchema(p));
  out.checks.push_back(ProbeImages(p));
  out.checks.push_back(ProbeStreaming(p));
  return out;
}

void to_json(nlohmann::json& j, const ProbeReport& r) {
  nlohmann::json checks = nlohmann::json::array();
  for (const ProbeCheck& c : r.checks) {
    checks.push_back(
        {{"name", c.name}, {"ok", c.ok}, {"seen", c.seen}, {"agent_does", c.agent_does}});
  }
  j = {{"url", r.url},
       {"models", r.models},
       {"round_trip_ms", r.round_trip_ms},
       {"usable", r.usable()},
       {"checks", checks}};
}

std::string FormatProbeReport(const ProbeReport& r) {
  std::ostringstream out;
  out << "model server: " << r.url << "\n";
  size_t width = 0;
  for (const ProbeCheck& c : r.checks) width = std::max(width, c.name.size());
  for (const ProbeCheck& c : r.checks) {
    out << "  " << c.name << std::string(width - c.name.size() + 2, ' ') << (c.ok ? "ok  " : "NO  ")
        << c.seen << "\n"
        << "  " << std::string(width + 6, ' ') << "-> " << c.agent_does << "\n";
  }
  out << (r.usable() ? "The openai backend can use this server.\n"
                     : "The openai backend cannot use this server: every turn would be answered on "
                       "board.\n");
  return out.str();
}

}  // namespace scadas
