#include "stop_signals.hpp"

#include <errno.h>
#include <fcntl.h>
#include <poll.h>
#include <signal.h>
#include <unistd.h>

#include <mutex>

namespace scadas::cli {
namespace {

std::atomic<bool> g_stop{false};
std::atomic<int> g_signal{0};
int g_pipe[2] = {-1, -1};  // [0] becomes readable, and stays so, once a stop arrived

extern "C" void OnStopSignal(int sig) {
  if (g_stop.exchange(true)) {
    // Second signal: the shutdown is stuck; end the way the signal would.
    signal(sig, SIG_DFL);
    raise(sig);
    return;
  }
  g_signal.store(sig);
  const int saved = errno;
  if (g_pipe[1] >= 0) {
    const char b = 1;
    [[maybe_unused]] ssize_t ignored = write(g_pipe[1], &b, 1);
  }
  errno = saved;
}

}  // namespace

void InstallStopSignals() {
  static std::once_flag once;
  std::call_once(once, [] {
    if (pipe2(g_pipe, O_CLOEXEC | O_NONBLOCK) != 0) g_pipe[0] = g_pipe[1] = -1;
    struct sigaction sa {};
    sa.sa_handler = OnStopSignal;
    sigemptyset(&sa.sa_mask);
    sa.sa_flags = 0;  // no SA_RESTART: see the header
    sigaction(SIGINT, &sa, nullptr);
    sigaction(SIGTERM, &sa, nullptr);
  });
}

const std::atomic<bool>& StopFlag() { return g_stop; }

bool StopRequested() { return g_stop.load(); }

std::string StopSignalName() {
  switch (g_signal.load()) {
    case SIGINT:
      return "SIGINT";
    case SIGTERM:
      return "SIGTERM";
    default:
      return "";
  }
}

bool WaitForStop(std::chrono::milliseconds timeout) {
  if (g_stop.load()) return true;
  if (g_pipe[0] < 0) {  // no pipe: poll the flag
    const auto until = std::chrono::steady_clock::now() + timeout;
    while (!g_stop.load() && std::chrono::steady_clock::now() < until) usleep(20000);
    return g_stop.load();
  }
  pollfd p{g_pipe[0], POLLIN, 0};
  poll(&p, 1, static_cast<int>(timeout.count()));  // EINTR: the flag says why
  return g_stop.load();
}

bool StopAwareLines::Next(std::string* line) {
  while (true) {
    if (g_stop.load()) return false;
    if (auto nl = buffered_.find('\n'); nl != std::string::npos) {
      *line = buffered_.substr(0, nl);
      buffered_.erase(0, nl + 1);
      return true;
    }
    if (eof_) {
      if (buffered_.empty()) return false;
      *line = std::move(buffered_);  // a last line without '\n'
      buffered_.clear();
      return true;
    }
    pollfd p[2] = {{fd_, POLLIN, 0}, {g_pipe[0], POLLIN, 0}};
    if (poll(p, g_pipe[0] >= 0 ? 2 : 1, g_pipe[0] >= 0 ? -1 : 100) < 0) {
      if (errno == EINTR) continue;
      return false;
    }
    if ((p[0].revents & (POLLIN | POLLHUP | POLLERR)) == 0) continue;
    char buf[4096];
    ssize_t n = read(fd_, buf, sizeof buf);
    if (n < 0) {
      if (errno == EINTR || errno == EAGAIN) continue;
      return false;
    }
    if (n == 0) eof_ = true;
    buffered_.append(buf, static_cast<size_t>(n));
  }
}

}  // namespace scadas::cli
