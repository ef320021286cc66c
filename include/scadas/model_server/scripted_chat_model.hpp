// ScriptedChatModel: a well-behaved fake model behind ChatTestServer.
//
// A test double, not a model: it refines like the local grammar, reports a
// fixed scene from any image, recommends the driver's earlier choice at this
// place when the data carries one (as the responder prompt asks) and the speed
// policy's own ceiling otherwise (never a value the data says the driver
// turned down here), and acts like the local actuator (the pending function
// on "yes", the asked-for call on "keep more distance"). Usage (prompt_tokens) is what
// scadas::TokenCounter counts for the request, so token figures track the
// prompts the backend really sent. Tests and `scadas eval` (latency and token
// sections) override pieces of it through `override_reply`.
#pragma once

#include <functional>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>

#include "scadas/backends/openai/prompt_builder.hpp"
#include "scadas/model_server/chat_test_server.hpp"

namespace scadas::testing {

// Which module a Chat Completions body comes from, by its system prompt:
// "refiner", "vision", "actuator" or "responder".
std::string ModuleOf(const nlohmann::json& body);

struct ScriptedChatModel {
  std::function<std::optional<CannedReply>(const std::string& module, const nlohmann::json& body)>
      override_reply;
  TokenCounter counter;

  // Thread-safe as long as override_reply is (the server calls it from one
  // thread per connection).
  CannedReply operator()(const ReceivedRequest& req);
};

}  // namespace scadas::testing
