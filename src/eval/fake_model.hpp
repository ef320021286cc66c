// Private to eval/: the model behind the evaluation's loopback Chat
// Completions server (testing::ChatTestServer).
//
// It is the scripted test double of the test suites (a stand-in, not an LLM:
// it refines like the local grammar and recommends the speed policy's own
// ceiling), plus what the evaluation needs on top:
//  - usage counted with scadas::TokenCounter on the request it received
//    (prompt) and the reply it sends (completion), so token figures follow
//    the prompts the backend really sent;
//  - fixed answer delays (the paper-like 1.5 s text / 8 s vision);
//  - optionally, vision answered with what the local scene analyser reads in
//    the frame (the bare double reports one fixed foggy highway for any
//    image, which would make recorded sessions say fog in a rainy street);
//  - optionally, real response envelopes ($SCADAS_REALDATA/openai: the
//    OpenAI reference examples, with their refusal, annotations, usage
//    details and service tier) around its answers, so the recorded sessions
//    went through the HTTP client's parser on real shapes.
// Thread-safe: the server calls it from one thread per connection.
#pragma once

#include <memory>
#include <mutex>
#include <nlohmann/json.hpp>
#include <string>

#include "scadas/backends/openai/llm_backend.hpp"
#include "scadas/backends/openai/prompt_builder.hpp"
#include "scadas/core/scene_analyzer.hpp"
#include "scadas/model_server/chat_test_server.hpp"
#include "scadas/model_server/scripted_chat_model.hpp"

namespace scadas::eval {

struct FakeModelOptions {
  double text_delay_s = 0;
  double vision_delay_s = 0;
  bool vision_from_local_analyser = false;
  // A directory holding chat_default.response.json and
  // chat_functions_tool_calls.response.json; "" or missing files: the
  // double's own minimal envelopes.
  std::string envelopes_dir;
};

class FakeModel {
 public:
  explicit FakeModel(FakeModelOptions options = {});
  testing::CannedReply operator()(const testing::ReceivedRequest& req);
  // True when both real envelopes were found and are used.
  bool real_envelopes() const { return !text_envelope_.is_null() && !tool_envelope_.is_null(); }

 private:
  std::optional<testing::CannedReply> LocalVision(const nlohmann::json& body);
  std::string Envelope(nlohmann::json reply) const;

  FakeModelOptions options_;
  testing::ScriptedChatModel scripted_;
  TokenCounter counter_;
  nlohmann::json text_envelope_, tool_envelope_;
  std::mutex vision_mu_;  // one local analyser, one frame at a time
  std::unique_ptr<SceneAnalyzer> local_vision_;
};

// Backend options pointing the openai backend at `server`: no retries (a
// test double that fails has a bug), a timeout well above `max_delay_s`.
OpenAiBackendOptions FakeBackendOptions(const testing::ChatTestServer& server, HistoryMode mode,
                                        double max_delay_s);

}  // namespace scadas::eval
