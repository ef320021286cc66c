// The network sessions: one HTTP connection (which may become a WebSocket)
// and one connected page. Both run on the network thread only.
// Private to src/server.
#pragma once

// First: Boost.Asio's awaitable.hpp uses std::exchange without including it.
#include <atomic>
#include <boost/asio.hpp>
#include <boost/beast.hpp>
#include <boost/beast/websocket.hpp>
#include <deque>
#include <memory>
#include <optional>
#include <string>
#include <utility>

#include "hub.hpp"

namespace scadas::server {

// Accepts connections on hub->acceptor until it is closed.
void Accept(Hub* hub);

class WsSession : public std::enable_shared_from_this<WsSession> {
 public:
  WsSession(boost::asio::ip::tcp::socket socket, Hub* hub);
  int id() const { return id_; }
  // This page's messages waiting on the engine (ServerOptions::max_queued_per_client).
  // Shared with the queued tasks, which may outlive the session.
  const std::shared_ptr<std::atomic<int>>& queued() const { return queued_; }

  void Accept(boost::beast::http::request<boost::beast::http::string_body> req);
  // Frames are dropped for a client that is behind; a client that cannot
  // even take the text messages is disconnected.
  void Send(std::shared_ptr<const std::string> data, bool binary);
  void Close();

  // Push-to-talk: audio_start opens this page's recording, binary messages
  // append to it, audio_end takes it (empty: none was open).
  void BeginAudio() { audio_ = std::string(); }
  std::optional<std::string> TakeAudio() {
    std::optional<std::string> a = std::move(audio_);
    audio_.reset();
    return a;
  }

 private:
  struct Out {
    std::shared_ptr<const std::string> data;
    bool binary;
  };

  void Read();
  void OnRead(boost::beast::error_code ec, std::size_t n);
  void Write();

  boost::beast::websocket::stream<boost::beast::tcp_stream> ws_;
  boost::beast::flat_buffer buffer_;
  Hub* hub_;
  int id_;
  std::deque<Out> queue_;
  std::optional<std::string> audio_;  // the recording open since audio_start
  bool closed_ = false;
  std::shared_ptr<std::atomic<int>> queued_ = std::make_shared<std::atomic<int>>(0);
};

}  // namespace scadas::server
