// ScriptedChatModel: a well-behaved fake model behind ChatTestServer.
//
// A test double, not a model: it refines like the local grammar, reports a
// fixed scene from any image, recommends the speed policy's own ceiling and
// calls the pending function on "yes". Usage (prompt_tokens) is what
// scadas::TokenCounter counts for the request, so token figures track the
// prompts the backend really sent. Tests and `scadas eval` (latency and token
// sections) override pieces of it through `override_reply`.
#pragma once

#include <functional>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>

#include "scadas/prompt_builder.hpp"
#include "support/chat_test_server.hpp"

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
