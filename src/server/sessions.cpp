#include "sessions.hpp"

#include <spdlog/spdlog.h>

#include <chrono>
#include <optional>

namespace scadas::server {

namespace beast = boost::beast;
namespace http = beast::http;
namespace websocket = beast::websocket;
namespace asio = boost::asio;
using tcp = asio::ip::tcp;

// ---------------------------------------------------------------- WebSocket session

WsSession::WsSession(tcp::socket socket, Hub* hub)
    : ws_(std::move(socket)), hub_(hub), id_(hub->NextClientId()) {}

void WsSession::Accept(http::request<http::string_body> req) {
  ws_.set_option(websocket::stream_base::timeout::suggested(beast::role_type::server));
  ws_.set_option(websocket::stream_base::decorator(
      [](websocket::response_type& res) { res.set(http::field::server, "scadas"); }));
  ws_.read_message_max(hub_->options().hard_message_bytes);
  ws_.async_accept(req, [self = shared_from_this()](beast::error_code ec) {
    if (ec) return;
    self->hub_->Register(self);
    self->hub_->SendHello(self);
    self->Read();
  });
}

void WsSession::Send(std::shared_ptr<const std::string> data, bool binary) {
  if (closed_) return;
  // Camera frames are dropped for a page that is behind; reply audio is not.
  if (binary && queue_.size() > 4 && data->rfind("RIFF", 0) != 0) return;
  if (queue_.size() > 512) {
    Close();
    return;
  }
  queue_.push_back({std::move(data), binary});
  if (queue_.size() == 1) Write();
}

void WsSession::Close() {
  if (closed_) return;
  closed_ = true;
  ws_.async_close(websocket::close_code::going_away,
                  [self = shared_from_this()](beast::error_code) {});
}

void WsSession::Read() {
  ws_.async_read(buffer_, [self = shared_from_this()](beast::error_code ec, std::size_t n) {
    self->OnRead(ec, n);
  });
}

void WsSession::OnRead(beast::error_code ec, std::size_t n) {
  if (ec) {
    hub_->Unregister(shared_from_this());
    return;
  }
  std::string text = beast::buffers_to_string(buffer_.data());
  buffer_.consume(buffer_.size());
  const size_t max_audio =
      static_cast<size_t>(hub_->options().max_audio_s * kSpeechRate * 2);  // 16-bit samples
  if (!ws_.got_text() && audio_ && audio_->size() + text.size() <= max_audio) {
    audio_->append(text);  // push-to-talk PCM
  } else if (!ws_.got_text()) {
    const bool over = audio_.has_value();
    audio_.reset();
    hub_->SendTo(
        weak_from_this(),
        {{"type", "error"},
         {"error",
          {{"message", over ? "the recording is longer than " +
                                  std::to_string(static_cast<int>(hub_->options().max_audio_s)) +
                                  " s and was dropped"
                            : "binary messages are audio after audio_start; send JSON text"},
           {"type", over ? "payload_too_large" : "invalid_request_error"}}}});
  } else if (n > hub_->options().max_message_bytes) {
    hub_->SendTo(weak_from_this(),
                 {{"type", "error"},
                  {"error",
                   {{"message", "message of " + std::to_string(n) + " bytes is over the limit of " +
                                    std::to_string(hub_->options().max_message_bytes)},
                    {"type", "payload_too_large"}}}});
  } else {
    hub_->OnWsMessage(shared_from_this(), text);
  }
  Read();
}

void WsSession::Write() {
  ws_.binary(queue_.front().binary);
  ws_.async_write(asio::buffer(*queue_.front().data),
                  [self = shared_from_this()](beast::error_code ec, std::size_t) {
                    self->queue_.pop_front();
                    if (ec) {
                      self->queue_.clear();
                      return;
                    }
                    if (!self->queue_.empty() && !self->closed_) self->Write();
                  });
}

// ---------------------------------------------------------------- HTTP session

namespace {

class HttpSession : public std::enable_shared_from_this<HttpSession> {
 public:
  HttpSession(tcp::socket socket, Hub* hub) : stream_(std::move(socket)), hub_(hub) {}

  void Read() {
    parser_.emplace();
    parser_->body_limit(hub_->options().max_body_bytes);
    parser_->header_limit(16 * 1024);
    stream_.expires_after(std::chrono::seconds(60));
    http::async_read(
        stream_, buffer_, *parser_,
        [self = shared_from_this()](beast::error_code ec, std::size_t) { self->OnRead(ec); });
  }

 private:
  void OnRead(beast::error_code ec) {
    if (ec == http::error::end_of_stream || ec == beast::error::timeout ||
        ec == asio::error::operation_aborted) {
      beast::error_code ignored;
      stream_.socket().shutdown(tcp::socket::shutdown_send, ignored);
      return;
    }
    if (ec == http::error::body_limit) {
      return Write(ErrorReply(413,
                              "request body over the limit of " +
                                  std::to_string(hub_->options().max_body_bytes) + " bytes",
                              "payload_too_large"),
                   11, false);
    }
    if (ec == http::error::header_limit) {
      return Write(ErrorReply(431, "request headers too large", "invalid_request_error"), 11,
                   false);
    }
    if (ec) {
      if (ec.category() == http::make_error_code(http::error::bad_target).category()) {
        return Write(
            ErrorReply(400, "malformed HTTP request: " + ec.message(), "invalid_request_error"), 11,
            false);
      }
      return;  // the peer went away
    }
    http::request<http::string_body> req = parser_->release();
    if (websocket::is_upgrade(req)) {
      Request r = MakeRequest(req);
      if (r.path != "/ws")
        return Write(ErrorReply(404, "WebSocket lives at /ws", "not_found_error"), req.version(),
                     false);
      // WebSocket clients from other sites are refused even without a token.
      Request check = r;
      check.method = "WS";
      if (std::optional<Reply> refused = hub_->Admit(check, true))
        return Write(std::move(*refused), req.version(), false);
      stream_.expires_never();
      std::make_shared<WsSession>(stream_.release_socket(), hub_)->Accept(std::move(req));
      return;
    }
    const unsigned version = req.version();
    const bool keep_alive = req.keep_alive();
    const bool head = req.method() == http::verb::head;
    Request r = MakeRequest(req);
    auto self = shared_from_this();
    hub_->Dispatch(r, [self, version, keep_alive, head](Reply reply) {
      asio::post(self->stream_.get_executor(),
                 [self, reply = std::move(reply), version, keep_alive, head]() mutable {
                   if (head) reply.body.clear();
                   self->Write(std::move(reply), version, keep_alive);
                 });
    });
  }

  void Write(Reply reply, unsigned version, bool keep_alive) {
    auto res = std::make_shared<http::response<http::string_body>>(
        static_cast<http::status>(reply.status), version);
    res->set(http::field::server, "scadas");
    res->set(http::field::content_type, reply.content_type);
    res->set(http::field::cache_control, "no-store");
    res->set("X-Content-Type-Options", "nosniff");
    res->body() = std::move(reply.body);
    res->keep_alive(keep_alive && !reply.close);
    res->prepare_payload();
    http::async_write(stream_, *res,
                      [self = shared_from_this(), res](beast::error_code ec, std::size_t) {
                        if (ec) return;
                        if (!res->keep_alive()) {
                          beast::error_code ignored;
                          self->stream_.socket().shutdown(tcp::socket::shutdown_send, ignored);
                          return;
                        }
                        self->Read();
                      });
  }

  beast::tcp_stream stream_;
  beast::flat_buffer buffer_;
  std::optional<http::request_parser<http::string_body>> parser_;
  Hub* hub_;
};

}  // namespace

void Accept(Hub* hub) {
  hub->acceptor.async_accept(asio::make_strand(hub->ioc),
                             [hub](beast::error_code ec, tcp::socket socket) {
                               if (ec) {
                                 if (ec == asio::error::operation_aborted) return;
                                 spdlog::warn("serve: accept failed: {}", ec.message());
                               } else {
                                 // A turn's reply follows the telemetry sent just
                                 // before it: with Nagle it would wait for the
                                 // page's delayed ACK (40 ms a turn).
                                 beast::error_code ignored;
                                 socket.set_option(tcp::no_delay(true), ignored);
                                 std::make_shared<HttpSession>(std::move(socket), hub)->Read();
                               }
                               Accept(hub);
                             });
}

}  // namespace scadas::server
