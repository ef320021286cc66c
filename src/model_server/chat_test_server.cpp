#include "scadas/model_server/chat_test_server.hpp"

#include <atomic>
#include <boost/asio.hpp>
#include <boost/beast.hpp>
#include <chrono>

namespace scadas::testing {

namespace beast = boost::beast;
namespace http = beast::http;
using tcp = boost::asio::ip::tcp;

CannedReply TextReply(const std::string& content, int prompt_tokens, int completion_tokens) {
  nlohmann::json j = {{"id", "chatcmpl-test"},
                      {"object", "chat.completion"},
                      {"choices",
                       {{{"index", 0},
                         {"message", {{"role", "assistant"}, {"content", content}}},
                         {"finish_reason", "stop"}}}},
                      {"usage",
                       {{"prompt_tokens", prompt_tokens},
                        {"completion_tokens", completion_tokens},
                        {"total_tokens", prompt_tokens + completion_tokens}}}};
  return {200, j.dump(), {}, 0, false, {}};
}

CannedReply ToolCallReply(const std::string& name, const nlohmann::json& arguments) {
  nlohmann::json j = {
      {"id", "chatcmpl-test"},
      {"object", "chat.completion"},
      {"choices",
       {{{"index", 0},
         {"message",
          {{"role", "assistant"},
           {"content", nullptr},
           {"tool_calls",
            {{{"id", "call_1"},
              {"type", "function"},
              {"function", {{"name", name}, {"arguments", arguments.dump()}}}}}}}},
         {"finish_reason", "tool_calls"}}}},
      {"usage", {{"prompt_tokens", 150}, {"completion_tokens", 12}, {"total_tokens", 162}}}};
  return {200, j.dump(), {}, 0, false, {}};
}

CannedReply ErrorReply(int status, const std::string& message, const std::string& type) {
  nlohmann::json j = {
      {"error", {{"message", message}, {"type", type}, {"param", nullptr}, {"code", nullptr}}}};
  return {status, j.dump(), {}, 0, false, {}};
}

CannedReply NotFoundReply() { return ErrorReply(404, "not found"); }

std::optional<nlohmann::json> ChatRequestBody(const ReceivedRequest& req) {
  nlohmann::json body = req.Json();
  if (!body.is_object() || !body.contains("messages") || !body["messages"].is_array() ||
      body["messages"].empty()) {
    return std::nullopt;
  }
  return body;
}

struct ChatTestServer::Impl {
  Handler handler;
  boost::asio::io_context ioc;
  tcp::acceptor acceptor{ioc};
  std::thread accept_thread;
  std::vector<std::thread> connections;
  std::atomic<bool> stopping{false};
  mutable std::mutex mu;
  std::vector<ReceivedRequest> received;

  // The reply's pieces as chunks, each after its delay; false when the
  // client went away.
  static bool WritePaced(tcp::socket& socket, unsigned version, const CannedReply& reply) {
    beast::error_code ec;
    http::response<http::empty_body> res{static_cast<http::status>(reply.status), version};
    res.set(http::field::content_type, "text/event-stream");
    for (const auto& [k, v] : reply.headers) res.set(k, v);
    res.chunked(true);
    http::response_serializer<http::empty_body> sr{res};
    http::write_header(socket, sr, ec);
    for (const auto& [delay, piece] : reply.paced) {
      if (ec) return false;
      if (delay > 0) std::this_thread::sleep_for(std::chrono::duration<double>(delay));
      boost::asio::write(socket, http::make_chunk(boost::asio::buffer(piece)), ec);
    }
    if (!ec) boost::asio::write(socket, http::make_chunk_last(), ec);
    return !ec;
  }

  // Waits `s` seconds; false when the server is stopping meanwhile.
  bool Sleep(double s) {
    auto until = std::chrono::steady_clock::now() + std::chrono::duration<double>(s);
    while (std::chrono::steady_clock::now() < until) {
      if (stopping) return false;
      std::this_thread::sleep_for(std::chrono::milliseconds(10));
    }
    return true;
  }

  // A model that never answers: the request is held until the client
  // closes the connection (or the server stops).
  void WaitForHangUp(tcp::socket& socket) {
    beast::error_code ec;
    socket.non_blocking(true, ec);
    char byte;
    while (!stopping) {
      socket.read_some(boost::asio::buffer(&byte, 1), ec);
      if (ec && ec != boost::asio::error::would_block) return;  // closed
      std::this_thread::sleep_for(std::chrono::milliseconds(10));
    }
  }

  void Serve(tcp::socket socket) {
    beast::error_code ec;
    beast::flat_buffer buffer;
    while (!stopping) {
      http::request<http::string_body> req;
      http::read(socket, buffer, req, ec);
      if (ec) return;
      ReceivedRequest r;
      r.method = std::string(req.method_string());
      r.target = std::string(req.target());
      for (const auto& field : req) {
        std::string name(field.name_string());
        for (auto& c : name) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
        r.headers[name] = std::string(field.value());
      }
      r.body = req.body();
      {
        std::lock_guard<std::mutex> lock(mu);
        received.push_back(r);
      }
      CannedReply reply = handler(r);
      if (reply.delay_s < 0) {
        WaitForHangUp(socket);
        return;
      }
      if (reply.delay_s > 0 && !Sleep(reply.delay_s)) return;
      if (reply.hang_up) {
        socket.shutdown(tcp::socket::shutdown_both, ec);
        return;
      }
      if (!reply.paced.empty()) {
        if (!WritePaced(socket, req.version(), reply)) return;
        continue;
      }
      http::response<http::string_body> res{static_cast<http::status>(reply.status), req.version()};
      res.set(http::field::content_type, "application/json");
      for (const auto& [k, v] : reply.headers) res.set(k, v);
      res.body() = reply.body;
      res.keep_alive(req.keep_alive());
      res.prepare_payload();
      http::write(socket, res, ec);
      if (ec || !res.keep_alive()) return;
    }
  }
};

ChatTestServer::ChatTestServer(Handler handler, unsigned short port)
    : impl_(std::make_unique<Impl>()) {
  impl_->handler = std::move(handler);
  tcp::endpoint ep(boost::asio::ip::make_address("127.0.0.1"), port);
  impl_->acceptor.open(ep.protocol());
  impl_->acceptor.set_option(boost::asio::socket_base::reuse_address(true));
  impl_->acceptor.bind(ep);
  impl_->acceptor.listen();
  port_ = impl_->acceptor.local_endpoint().port();
  impl_->accept_thread = std::thread([impl = impl_.get()] {
    while (!impl->stopping) {
      tcp::socket socket(impl->ioc);
      beast::error_code ec;
      impl->acceptor.accept(socket, ec);
      if (ec || impl->stopping) break;
      std::lock_guard<std::mutex> lock(impl->mu);
      impl->connections.emplace_back(
          [impl, s = std::move(socket)]() mutable { impl->Serve(std::move(s)); });
    }
  });
}

ChatTestServer::~ChatTestServer() {
  impl_->stopping = true;
  // Wake the blocking accept with a connection of our own.
  try {
    boost::asio::io_context ioc;
    tcp::socket s(ioc);
    s.connect(tcp::endpoint(boost::asio::ip::make_address("127.0.0.1"),
                            static_cast<unsigned short>(port_)));
  } catch (...) {
  }
  impl_->accept_thread.join();
  beast::error_code ec;
  impl_->acceptor.close(ec);
  std::vector<std::thread> threads;
  {
    std::lock_guard<std::mutex> lock(impl_->mu);
    threads.swap(impl_->connections);
  }
  for (auto& t : threads) t.join();
}

std::vector<ReceivedRequest> ChatTestServer::requests() const {
  std::lock_guard<std::mutex> lock(impl_->mu);
  return impl_->received;
}

}  // namespace scadas::testing
