// The server's hub: the engine, the connected pages, and the front doors
// of both transports, which check a request or message, find its operation
// in the one table (operations.hpp) and answer in the one error shape.
// Private to src/server.
#pragma once

// First: Boost.Asio's awaitable.hpp uses std::exchange without including it.
#include <atomic>
#include <boost/asio.hpp>
#include <functional>
#include <memory>
#include <nlohmann/json.hpp>
#include <optional>
#include <set>
#include <string>
#include <utility>

#include "engine.hpp"
#include "http_wire.hpp"
#include "operations.hpp"

namespace scadas::server {

class WsSession;

class Hub {
 public:
  Hub(DriveSession session, ServerOptions options);

  boost::asio::io_context ioc;
  boost::asio::ip::tcp::acceptor acceptor{ioc};
  const ServerOptions& options() const { return options_; }
  Engine& engine() { return engine_; }

  // Network thread: every connected page.
  void Register(const std::shared_ptr<WsSession>& s);
  void Unregister(const std::shared_ptr<WsSession>& s);
  void Broadcast(std::shared_ptr<const std::string> data, bool binary);
  void CloseAll();
  int clients() const { return clients_.load(); }
  int NextClientId() { return ++next_client_; }

  // Checks the token and the Origin; an error reply when refused.
  std::optional<Reply> Admit(const Request& r, bool api) const;

  // Answers one HTTP request; `done` may be called from the engine thread.
  // Never throws: an exception becomes a 500 in the one error shape.
  void Dispatch(const Request& r, std::function<void(Reply)> done);
  // One WebSocket text message from a page.
  void OnWsMessage(const std::shared_ptr<WsSession>& s, const std::string& text);
  void SendTo(const std::weak_ptr<WsSession>& s, const nlohmann::json& j);
  void SendHello(const std::shared_ptr<WsSession>& s);

 private:
  // Reads `in` for `op` and runs its work: on the engine thread through
  // `post` (false: the queue is full, answered "busy"), or at once when the
  // operation needs no engine. `answer` may be called on the engine thread.
  void Run(const Operation& op, const OperationInput& in,
           const std::function<bool(std::function<void()>)>& post,
           std::function<void(Result<Answer>)> answer);
  // Engine::Post within the page's own share of the queue; false: "busy".
  bool PostFor(const std::shared_ptr<WsSession>& s, std::function<void()> task);
  void SendText(const std::weak_ptr<WsSession>& s, std::string text);
  // An "error" message to one page, with the id of the message it answers.
  void SendError(const std::weak_ptr<WsSession>& s, const Status& error, const nlohmann::json& id);

  ServerOptions options_;
  Engine engine_;
  std::set<std::shared_ptr<WsSession>> sessions_;  // network thread only
  std::atomic<int> clients_{0};
  std::atomic<int> next_client_{0};
};

}  // namespace scadas::server
