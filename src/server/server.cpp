// scadas serve: HTTP + WebSocket on Boost.Beast. One network thread runs
// every socket (sessions.cpp); the engine thread (engine.cpp) runs every
// turn. Both transports reach the same operations (operations.cpp) through
// the hub's front doors (hub.cpp), which never throw.
#include "scadas/server/server.hpp"

#include <spdlog/spdlog.h>

#include <boost/asio.hpp>
#include <chrono>
#include <condition_variable>
#include <mutex>
#include <thread>

#include "http_wire.hpp"
#include "hub.hpp"
#include "sessions.hpp"

namespace scadas {

namespace beast = boost::beast;
namespace asio = boost::asio;
using tcp = asio::ip::tcp;

// ---------------------------------------------------------------- Server

struct Server::Impl {
  std::unique_ptr<server::Hub> hub;
  std::thread net;
  std::mutex mu;
  std::condition_variable cv;
  bool stopped = false;
  int port = 0;
  std::string host;
};

Server::Server(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}

Server::~Server() { Stop(); }

Result<std::unique_ptr<Server>> Server::Start(DriveSession session, ServerOptions options) {
  if (session.agent == nullptr || session.vehicle == nullptr) {
    return Status::InvalidArgument("the server needs an agent and a vehicle");
  }
  if (options.port < 0 || options.port > 65535)
    return Status::InvalidArgument("port must be 0..65535");
  if (!server::IsLoopbackHost(options.host) && options.token.empty()) {
    return Status::InvalidArgument(
        "binding " + options.host +
        " (beyond this machine) needs a token: pass --token or set SCADAS_TOKEN");
  }
  auto impl = std::make_unique<Impl>();
  impl->host = options.host;
  const std::string host = options.host == "localhost" ? "127.0.0.1" : options.host;
  impl->hub = std::make_unique<server::Hub>(std::move(session), std::move(options));
  server::Hub* hub = impl->hub.get();
  beast::error_code ec;
  asio::ip::address address = asio::ip::make_address(host, ec);
  if (ec) return Status::InvalidArgument("bad host address '" + host + "': " + ec.message());
  tcp::endpoint ep(address, static_cast<unsigned short>(hub->options().port));
  hub->acceptor.open(ep.protocol(), ec);
  if (!ec) hub->acceptor.set_option(asio::socket_base::reuse_address(true), ec);
  if (!ec) hub->acceptor.bind(ep, ec);
  if (!ec) hub->acceptor.listen(asio::socket_base::max_listen_connections, ec);
  if (ec) {
    return Status::IOError("cannot listen on " + host + ":" + std::to_string(hub->options().port) +
                           ": " + ec.message());
  }
  impl->port = hub->acceptor.local_endpoint().port();
  server::Accept(hub);
  hub->engine().Start();
  impl->net = std::thread([hub] {
    try {
      hub->ioc.run();
    } catch (const std::exception& e) {
      spdlog::error("serve: network loop stopped: {}", e.what());
    }
  });
  return std::unique_ptr<Server>(new Server(std::move(impl)));
}

int Server::port() const { return impl_->port; }

std::string Server::url() const {
  std::string h = impl_->host;
  if (h.find(':') != std::string::npos) h = "[" + h + "]";
  return "http://" + h + ":" + std::to_string(impl_->port) + "/";
}

void Server::Wait() {
  std::unique_lock<std::mutex> lock(impl_->mu);
  impl_->cv.wait(lock, [this] { return impl_->stopped; });
}

void Server::Stop() {
  {
    std::lock_guard<std::mutex> lock(impl_->mu);
    if (impl_->stopped) return;
    impl_->stopped = true;
  }
  impl_->cv.notify_all();
  server::Hub* hub = impl_->hub.get();
  hub->engine().Stop();
  asio::post(hub->ioc, [hub] {
    beast::error_code ec;
    hub->acceptor.close(ec);
    hub->CloseAll();
  });
  // Give the close frames a moment, then stop the loop.
  std::this_thread::sleep_for(std::chrono::milliseconds(50));
  hub->ioc.stop();
  if (impl_->net.joinable()) impl_->net.join();
}

}  // namespace scadas
