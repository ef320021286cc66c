// How the long-running commands (sim, serve, demo, chat) stop on SIGINT
// (Ctrl-C) and SIGTERM: the handler only sets a flag and writes a byte to a
// self-pipe. The command's loop reads the flag (or wakes on the pipe) and
// winds down as at any other end: rates and summaries printed, SUMO closed
// through TraCI, exit 0. A second signal while stopping ends the process the
// default way, for a shutdown that hangs.
//
// The handlers are installed without SA_RESTART, so a read or a ZeroMQ call
// blocked on the thread the signal lands on returns EINTR. Everywhere in
// scadas that is a cue to look at the stop flag, never an error.
#pragma once

#include <atomic>
#include <chrono>
#include <string>

namespace scadas::cli {

// Installs the SIGINT and SIGTERM handlers (once; later calls do nothing).
void InstallStopSignals();

// Set once SIGINT or SIGTERM arrived; hand it to BridgeOptions::stop or
// DemoOptions::stop so library loops end on it too.
const std::atomic<bool>& StopFlag();
bool StopRequested();
// "SIGINT" or "SIGTERM" once one arrived, else "".
std::string StopSignalName();

// Sleeps up to `timeout`, or less when a stop signal arrives; true if stopped.
bool WaitForStop(std::chrono::milliseconds timeout);

// Lines of a file descriptor (stdin), read so that a stop signal ends the
// wait for the next one even when the reading thread is not the one the
// signal lands on.
class StopAwareLines {
 public:
  explicit StopAwareLines(int fd) : fd_(fd) {}
  // The next line without its '\n'; false at end of input, on a read error,
  // or when a stop signal arrived.
  bool Next(std::string* line);

 private:
  int fd_;
  std::string buffered_;
  bool eof_ = false;
};

}  // namespace scadas::cli
