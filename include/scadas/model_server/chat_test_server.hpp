// A Chat Completions test server on a real loopback socket (Boost.Beast):
// the test double at the one network edge we cannot reach, the LLM provider.
// Each request is recorded and answered by a handler the test supplies.
#pragma once

#include <functional>
#include <map>
#include <memory>
#include <mutex>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <thread>
#include <utility>
#include <vector>

namespace scadas::testing {

struct ReceivedRequest {
  std::string method;
  std::string target;                          // path and query
  std::map<std::string, std::string> headers;  // lower-case names
  std::string body;
  nlohmann::json Json() const { return nlohmann::json::parse(body, nullptr, false); }
};

struct CannedReply {
  int status = 200;
  std::string body;
  std::vector<std::pair<std::string, std::string>> headers;
  double delay_s = 0;    // answer after this long (a slow model); < 0: never answer
  bool hang_up = false;  // close the connection without answering
  // When set, the body is sent in these pieces (chunked transfer), each
  // after its delay in seconds: a model streaming tokens at its own pace.
  std::vector<std::pair<double, std::string>> paced = {};
};

// A 200 reply with assistant text and usage.
CannedReply TextReply(const std::string& content, int prompt_tokens = 100,
                      int completion_tokens = 20);
// A 200 reply with one tool call (arguments as the JSON string OpenAI sends).
CannedReply ToolCallReply(const std::string& name, const nlohmann::json& arguments);
// An OpenAI-shaped error body.
CannedReply ErrorReply(int status, const std::string& message,
                       const std::string& type = "invalid_request_error");
// What a server answers a request for an endpoint it does not have (404).
CannedReply NotFoundReply();

// The body of a Chat Completions request: a JSON object with a non-empty
// "messages" array. Anything else (a GET /props, /api/show or /tokenize, a
// body that is not JSON) is nullopt: each handler answers it its own way,
// never by crashing the server.
std::optional<nlohmann::json> ChatRequestBody(const ReceivedRequest& req);

class ChatTestServer {
 public:
  using Handler = std::function<CannedReply(const ReceivedRequest&)>;
  // Listens on 127.0.0.1:`port` (0: a free port the system picks).
  explicit ChatTestServer(Handler handler, unsigned short port = 0);
  ~ChatTestServer();
  ChatTestServer(const ChatTestServer&) = delete;
  ChatTestServer& operator=(const ChatTestServer&) = delete;

  int port() const { return port_; }
  std::string base_url() const { return "http://127.0.0.1:" + std::to_string(port_) + "/v1"; }
  std::string root_url() const { return "http://127.0.0.1:" + std::to_string(port_); }
  std::vector<ReceivedRequest> requests() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
  int port_ = 0;
};

}  // namespace scadas::testing
