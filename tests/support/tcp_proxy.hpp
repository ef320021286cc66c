// TcpProxy: a port on 127.0.0.1 that forwards to another, and can fail the
// way networks do: Cut() drops every connection and refuses new ones (reset
// at once), Blackhole() keeps them open and forwards nothing (a silent
// peer), Restore() forwards again.
#pragma once

#include <atomic>
#include <memory>
#include <mutex>
#include <thread>
#include <vector>

#include "scadas/core/status.hpp"

namespace scadas::testing {

class TcpProxy {
 public:
  static Result<std::unique_ptr<TcpProxy>> Start(int target_port);
  TcpProxy(const TcpProxy&) = delete;
  TcpProxy& operator=(const TcpProxy&) = delete;
  ~TcpProxy();

  int port() const { return port_; }
  void Cut();
  void Blackhole();
  void Restore();

 private:
  enum class Mode { kForward, kCut, kBlackhole };
  TcpProxy() = default;
  void Accept();
  void Pump(int client, int server);

  int listen_fd_ = -1;
  int port_ = 0;
  int target_port_ = 0;
  std::atomic<Mode> mode_{Mode::kForward};
  std::atomic<bool> done_{false};
  std::thread acceptor_;
  std::mutex mu_;
  std::vector<std::thread> pumps_;
};

}  // namespace scadas::testing
