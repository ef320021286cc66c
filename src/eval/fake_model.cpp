#include "fake_model.hpp"

#include <filesystem>
#include <fstream>

#include "scadas/backends/local/local_modules.hpp"
#include "scadas/vision/local_scene_analyzer.hpp"

namespace scadas::eval {
namespace {

// Standard base64 (the data URIs the vision module sends); nullopt on bad input.
std::optional<std::string> Base64Decode(const std::string& in) {
  auto value = [](char c) -> int {
    if (c >= 'A' && c <= 'Z') return c - 'A';
    if (c >= 'a' && c <= 'z') return c - 'a' + 26;
    if (c >= '0' && c <= '9') return c - '0' + 52;
    if (c == '+') return 62;
    if (c == '/') return 63;
    return -1;
  };
  std::string out;
  out.reserve(in.size() / 4 * 3);
  unsigned bits = 0;
  int have = 0;
  for (char c : in) {
    if (c == '=') break;
    int v = value(c);
    if (v < 0) return std::nullopt;
    bits = (bits << 6) | static_cast<unsigned>(v);
    have += 6;
    if (have >= 8) {
      have -= 8;
      out += static_cast<char>((bits >> have) & 0xff);
    }
  }
  return out;
}

// The image bytes of the first data-URI image in the last user message.
std::optional<std::string> ImageOf(const nlohmann::json& body) {
  const nlohmann::json& content = body["messages"].back()["content"];
  if (!content.is_array()) return std::nullopt;
  for (const auto& part : content) {
    if (part.value("type", "") != "image_url") continue;
    std::string url = part["image_url"].value("url", "");
    size_t comma = url.find(";base64,");
    if (url.rfind("data:", 0) != 0 || comma == std::string::npos) return std::nullopt;
    return Base64Decode(url.substr(comma + 8));
  }
  return std::nullopt;
}

nlohmann::json ReadJson(const std::filesystem::path& p) {
  std::ifstream in(p);
  if (!in) return nullptr;
  nlohmann::json j = nlohmann::json::parse(in, nullptr, false);
  bool usable = j.is_object() && j.contains("choices") && j["choices"].is_array() &&
                !j["choices"].empty() && j["choices"][0].contains("message") && j.contains("usage");
  return usable ? j : nlohmann::json();
}

}  // namespace

FakeModel::FakeModel(FakeModelOptions options) : options_(std::move(options)) {
  if (!options_.envelopes_dir.empty()) {
    std::filesystem::path dir(options_.envelopes_dir);
    text_envelope_ = ReadJson(dir / "chat_default.response.json");
    tool_envelope_ = ReadJson(dir / "chat_functions_tool_calls.response.json");
    if (text_envelope_.is_null() || tool_envelope_.is_null()) text_envelope_ = tool_envelope_ = {};
  }
  if (options_.vision_from_local_analyser) local_vision_ = MakeLocalSceneAnalyzer();
}

std::optional<testing::CannedReply> FakeModel::LocalVision(const nlohmann::json& body) {
  std::optional<std::string> image = ImageOf(body);
  if (!image) return std::nullopt;
  Result<SceneAnalysis> a = [&] {
    std::lock_guard<std::mutex> lock(vision_mu_);
    return local_vision_->Analyze(*image);
  }();
  if (!a.ok()) return std::nullopt;
  nlohmann::json facts = a->facts;
  facts["confidence"] = a->confidence;
  facts["description"] = a->description;
  return testing::TextReply(facts.dump());
}

std::string FakeModel::Envelope(nlohmann::json reply) const {
  const nlohmann::json& msg = reply["choices"][0]["message"];
  bool tool = msg.contains("tool_calls") && !msg["tool_calls"].is_null();
  nlohmann::json e = tool ? tool_envelope_ : text_envelope_;
  nlohmann::json& m = e["choices"][0]["message"];
  if (tool) {
    m["tool_calls"] = msg["tool_calls"];
    m["content"] = nullptr;
  } else {
    m["content"] = msg["content"];
  }
  e["choices"][0]["finish_reason"] = reply["choices"][0]["finish_reason"];
  for (const char* k : {"prompt_tokens", "completion_tokens", "total_tokens"}) {
    e["usage"][k] = reply["usage"][k];
  }
  return e.dump();
}

testing::CannedReply FakeModel::operator()(const testing::ReceivedRequest& req) {
  nlohmann::json body = req.Json();
  std::string module = testing::ModuleOf(body);
  std::optional<testing::CannedReply> local;
  if (module == "vision" && local_vision_) local = LocalVision(body);
  testing::CannedReply reply = local ? *local : scripted_(req);
  reply.delay_s = module == "vision" ? options_.vision_delay_s : options_.text_delay_s;
  nlohmann::json j = nlohmann::json::parse(reply.body, nullptr, false);
  if (!j.is_object() || !j.contains("choices") || !j.contains("usage")) return reply;
  // Usage as a server would count it, tool calls included (the double's
  // canned tool-call reply says 150 prompt tokens whatever it was asked).
  const nlohmann::json& msg = j["choices"][0]["message"];
  std::string out =
      msg.value("content", nlohmann::json()).is_string() ? msg["content"].get<std::string>() : "";
  if (msg.contains("tool_calls")) out += msg["tool_calls"].dump();
  int prompt = counter_.CountMessages(body["messages"]) +
               counter_.CountTools(body.value("tools", nlohmann::json()));
  int completion = counter_.CountText(out);
  j["usage"] = {{"prompt_tokens", prompt},
                {"completion_tokens", completion},
                {"total_tokens", prompt + completion}};
  reply.body = real_envelopes() ? Envelope(j) : j.dump();
  return reply;
}

OpenAiBackendOptions FakeBackendOptions(const testing::ChatTestServer& server, HistoryMode mode,
                                        double max_delay_s) {
  OpenAiBackendOptions o;
  o.local_modules = MakeLocalModules;
  o.config.base_url = server.base_url();
  o.config.api_key = "test-double";
  o.config.max_retries = 0;
  o.config.timeout_ms = static_cast<long>(max_delay_s * 1000 * 3 + 5000);
  o.config.sleep = [](double) {};
  o.history = mode;
  // The sections measure the model, not the deadline (section 7 and 8 set it).
  o.turn_deadline_s = 0;
  return o;
}

}  // namespace scadas::eval
