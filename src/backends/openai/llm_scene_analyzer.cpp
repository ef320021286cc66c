// The model as the scene analyser (see llm_scene_analyzer.hpp).
#include "llm_scene_analyzer.hpp"

namespace scadas::llm {
namespace {

std::string MimeOf(const std::string& bytes) {
  if (bytes.size() > 3 && static_cast<unsigned char>(bytes[0]) == 0x89 && bytes[1] == 'P')
    return "image/png";
  return "image/jpeg";
}

}  // namespace

Result<SceneAnalysis> LlmSceneAnalyzer::Analyze(const std::string& image) {
  if (image.size() < 8)
    return Status::InvalidArgument("vision: the camera frame is empty or truncated");
  nlohmann::json user =
      nlohmann::json::array({{{"type", "text"}, {"text", "Describe this front-camera frame."}},
                             {{"type", "image_url"},
                              {"image_url",
                               {{"url", "data:" + MimeOf(image) + ";base64," + Base64Encode(image)},
                                {"detail", s_->image_detail}}}}});
  ChatRequest req;
  req.module = "vision";
  req.max_tokens = 500;
  req.response_format = s_->schemas["vision"];
  SceneAnalysis a;
  Result<ChatResponse> r = s_->Call(req, s_->Template("vision.txt"), user, &a.usage);
  if (!r.ok()) return r.status();
  Result<nlohmann::json> j = JsonObjectIn(r->content, "vision");
  if (!j.ok()) return j.status();
  if (Status st = SceneFactsFromJson(*j, &a.facts); !st.ok())
    return Status::InvalidArgument("vision: " + st.message());
  a.confidence = (*j).contains("confidence") && (*j)["confidence"].is_number()
                     ? (*j)["confidence"].get<double>()
                     : 0.5;
  a.weather_p = WeatherProbabilities::FromCall(a.facts.weather, a.confidence);
  // Fixed wording from the facts: the model's own sentence varies run to
  // run, and varying words moved the paper's recommendations.
  a.description = Describe(a.facts);
  return a;
}

}  // namespace scadas::llm

namespace scadas {

std::string Base64Encode(const std::string& in) {
  static const char* kAlphabet = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  std::string out;
  out.reserve((in.size() + 2) / 3 * 4);
  size_t i = 0;
  for (; i + 2 < in.size(); i += 3) {
    unsigned v = (static_cast<unsigned char>(in[i]) << 16) |
                 (static_cast<unsigned char>(in[i + 1]) << 8) |
                 static_cast<unsigned char>(in[i + 2]);
    out += kAlphabet[(v >> 18) & 63];
    out += kAlphabet[(v >> 12) & 63];
    out += kAlphabet[(v >> 6) & 63];
    out += kAlphabet[v & 63];
  }
  if (i < in.size()) {
    unsigned v = static_cast<unsigned char>(in[i]) << 16;
    if (i + 1 < in.size()) v |= static_cast<unsigned char>(in[i + 1]) << 8;
    out += kAlphabet[(v >> 18) & 63];
    out += kAlphabet[(v >> 12) & 63];
    out += i + 1 < in.size() ? kAlphabet[(v >> 6) & 63] : '=';
    out += '=';
  }
  return out;
}

}  // namespace scadas
