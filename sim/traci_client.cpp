#include "traci_client.hpp"

#include <arpa/inet.h>
#include <fcntl.h>
#include <netinet/in.h>
#include <netinet/tcp.h>
#include <signal.h>
#include <spawn.h>
#include <sys/socket.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <chrono>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <thread>

#include "traci_codec.hpp"
#include "traci_constants.hpp"

extern char** environ;

namespace scadas::sim {

Result<std::unique_ptr<TraciClient>> TraciClient::Connect(const std::string& host, int port,
                                                          double io_timeout_s) {
  int fd = ::socket(AF_INET, SOCK_STREAM, 0);
  if (fd < 0) return Status::IOError(std::string("socket: ") + std::strerror(errno));
  sockaddr_in addr{};
  addr.sin_family = AF_INET;
  addr.sin_port = htons(static_cast<std::uint16_t>(port));
  if (::inet_pton(AF_INET, host.c_str(), &addr.sin_addr) != 1) {
    ::close(fd);
    return Status::InvalidArgument("not an IPv4 address: " + host);
  }
  if (::connect(fd, reinterpret_cast<sockaddr*>(&addr), sizeof addr) != 0) {
    int e = errno;
    ::close(fd);
    return Status::Unavailable("cannot connect to TraCI at " + host + ":" + std::to_string(port) +
                               ": " + std::strerror(e));
  }
  int one = 1;
  ::setsockopt(fd, IPPROTO_TCP, TCP_NODELAY, &one, sizeof one);
  timeval tv{};
  tv.tv_sec = static_cast<time_t>(io_timeout_s);
  tv.tv_usec = static_cast<suseconds_t>((io_timeout_s - static_cast<double>(tv.tv_sec)) * 1e6);
  ::setsockopt(fd, SOL_SOCKET, SO_RCVTIMEO, &tv, sizeof tv);
  ::setsockopt(fd, SOL_SOCKET, SO_SNDTIMEO, &tv, sizeof tv);
  return std::unique_ptr<TraciClient>(new TraciClient(fd));
}

TraciClient::~TraciClient() {
  if (fd_ >= 0) ::close(fd_);
}

Status TraciClient::Broken(const std::string& what) {
  if (fd_ >= 0) ::close(fd_);
  fd_ = -1;
  return Status::Unavailable("SUMO is not reachable (" + what +
                             "); the sumo process has probably exited");
}

Status TraciClient::ReadExact(std::size_t n, std::string* into) {
  into->resize(n);
  std::size_t got = 0;
  while (got < n) {
    ssize_t r = ::recv(fd_, into->data() + got, n - got, 0);
    if (r < 0 && errno == EINTR) continue;
    if (r == 0) return Broken("connection closed");
    if (r < 0) {
      if (errno == EAGAIN || errno == EWOULDBLOCK) return Broken("no reply in time");
      return Broken(std::string("recv: ") + std::strerror(errno));
    }
    got += static_cast<std::size_t>(r);
  }
  return Status::Ok();
}

Result<std::string> TraciClient::Exchange(int cmd, const std::string& message) {
  if (fd_ < 0) return Status::Unavailable("the TraCI connection to SUMO is closed");
  std::size_t sent = 0;
  while (sent < message.size()) {
    ssize_t n = ::send(fd_, message.data() + sent, message.size() - sent, MSG_NOSIGNAL);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) return Broken(std::string("send: ") + std::strerror(errno));
    sent += static_cast<std::size_t>(n);
  }
  std::string head, body;
  if (Status s = ReadExact(4, &head); !s.ok()) return s;
  Result<std::size_t> length = traci::DecodeMessageLength(head);
  if (!length.ok()) return length.status();
  if (Status s = ReadExact(*length, &body); !s.ok()) return s;
  Result<std::string_view> after_status = traci::DecodeStatus(cmd, body);
  if (!after_status.ok()) return after_status.status();
  return std::string(*after_status);
}

Result<std::string> TraciClient::Get(int cmd, int response, int variable, const std::string& id,
                                     const std::string& param) {
  Result<std::string> reply = Exchange(cmd, traci::EncodeGetVariable(cmd, variable, id, param));
  if (!reply.ok()) return reply.status();
  Result<std::string_view> value = traci::DecodeGetValue(*reply, response, variable, id);
  if (!value.ok()) return value.status();
  return std::string(*value);
}

namespace {
// Decodes a get's typed value unless the get itself failed.
template <typename T>
Result<T> Decoded(const Result<std::string>& value, Result<T> (*decode)(std::string_view)) {
  if (!value.ok()) return value.status();
  return decode(*value);
}
}  // namespace

Result<TraciClient::Version> TraciClient::GetVersion() {
  return Decoded(Exchange(traci::kCmdGetVersion, traci::EncodeGetVersion()), traci::DecodeVersion);
}

Status TraciClient::SimulationStep(double target_s) {
  return Exchange(traci::kCmdSimStep, traci::EncodeSimulationStep(target_s)).status();
}

Result<double> TraciClient::GetTime() {
  return Decoded(Get(traci::kCmdGetSimVariable, traci::kResponseGetSimVariable, traci::kTime, ""),
                 traci::DecodeDouble);
}

Result<std::string> TraciClient::GetVehicle(int variable, const std::string& id,
                                            const std::string& param) {
  return Get(traci::kCmdGetVehicleVariable, traci::kResponseGetVehicleVariable, variable, id,
             param);
}

Result<std::vector<std::string>> TraciClient::GetVehicleIds() {
  return Decoded(GetVehicle(traci::kIdList, ""), traci::DecodeStringList);
}

Result<double> TraciClient::GetVehicleDouble(int variable, const std::string& id) {
  return Decoded(GetVehicle(variable, id), traci::DecodeDouble);
}

Result<int> TraciClient::GetVehicleInt(int variable, const std::string& id) {
  return Decoded(GetVehicle(variable, id), traci::DecodeInt);
}

Result<std::string> TraciClient::GetVehicleString(int variable, const std::string& id) {
  return Decoded(GetVehicle(variable, id), traci::DecodeString);
}

Result<Position2D> TraciClient::GetVehiclePosition(const std::string& id) {
  return Decoded(GetVehicle(traci::kPosition, id), traci::DecodePosition);
}

Result<std::optional<Leader>> TraciClient::GetLeader(const std::string& id, double lookahead_m) {
  return Decoded(GetVehicle(traci::kLeader, id, traci::EncodeTypedDouble(lookahead_m)),
                 traci::DecodeLeader);
}

Result<double> TraciClient::GetLaneMaxSpeed(const std::string& lane_id) {
  return Decoded(
      Get(traci::kCmdGetLaneVariable, traci::kResponseGetLaneVariable, traci::kMaxSpeed, lane_id),
      traci::DecodeDouble);
}

Status TraciClient::SetVehicleDouble(int variable, const std::string& id, double value) {
  return Exchange(traci::kCmdSetVehicleVariable,
                  traci::EncodeSetDouble(traci::kCmdSetVehicleVariable, variable, id, value))
      .status();
}

Status TraciClient::SetVehicleInt(int variable, const std::string& id, int value) {
  return Exchange(traci::kCmdSetVehicleVariable,
                  traci::EncodeSetInt(traci::kCmdSetVehicleVariable, variable, id, value))
      .status();
}

Status TraciClient::SetSpeed(const std::string& id, double mps) {
  return SetVehicleDouble(traci::kSpeed, id, mps);
}
Status TraciClient::SetMaxSpeed(const std::string& id, double mps) {
  return SetVehicleDouble(traci::kMaxSpeed, id, mps);
}
Status TraciClient::SetTau(const std::string& id, double s) {
  return SetVehicleDouble(traci::kTau, id, s);
}
Status TraciClient::SetLaneChangeMode(const std::string& id, int mode) {
  return SetVehicleInt(traci::kLaneChangeMode, id, mode);
}
Status TraciClient::SetSpeedMode(const std::string& id, int mode) {
  return SetVehicleInt(traci::kSpeedMode, id, mode);
}

Status TraciClient::ChangeLane(const std::string& id, int lane, double duration_s) {
  return Exchange(traci::kCmdSetVehicleVariable, traci::EncodeChangeLane(id, lane, duration_s))
      .status();
}

Status TraciClient::Close() {
  if (fd_ < 0) return Status::FailedPrecondition("already closed");
  Status s = Exchange(traci::kCmdClose, traci::EncodeClose()).status();
  if (fd_ >= 0) ::close(fd_);
  fd_ = -1;
  return s;
}

Result<int> FreeTcpPort() {
  int fd = ::socket(AF_INET, SOCK_STREAM, 0);
  if (fd < 0) return Status::IOError(std::string("socket: ") + std::strerror(errno));
  sockaddr_in addr{};
  addr.sin_family = AF_INET;
  addr.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  addr.sin_port = 0;
  socklen_t len = sizeof addr;
  if (::bind(fd, reinterpret_cast<sockaddr*>(&addr), sizeof addr) != 0 ||
      ::getsockname(fd, reinterpret_cast<sockaddr*>(&addr), &len) != 0) {
    int e = errno;
    ::close(fd);
    return Status::IOError(std::string("cannot find a free port: ") + std::strerror(e));
  }
  int port = ntohs(addr.sin_port);
  ::close(fd);
  return port;
}

Result<std::unique_ptr<SumoProcess>> SumoProcess::Start(const SumoLaunch& launch) {
  Result<int> port = FreeTcpPort();
  if (!port.ok()) return port.status();
  std::unique_ptr<SumoProcess> p(new SumoProcess());
  p->port_ = *port;
  p->log_path_ = launch.log_path;
  if (p->log_path_.empty()) {
    p->log_path_ =
        (std::filesystem::temp_directory_path() /
         ("scadas-sumo-" + std::to_string(::getpid()) + "-" + std::to_string(*port) + ".log"))
            .string();
  }
  std::vector<std::string> args{launch.binary};
  args.insert(args.end(), launch.args.begin(), launch.args.end());
  for (const char* a : {"--remote-port", "", "--num-clients", "1", "--no-step-log", "true"}) {
    args.emplace_back(a);
  }
  args[args.size() - 5] = std::to_string(*port);
  std::vector<char*> argv;
  for (auto& a : args) argv.push_back(a.data());
  argv.push_back(nullptr);

  posix_spawn_file_actions_t fa;
  posix_spawn_file_actions_init(&fa);
  posix_spawn_file_actions_addopen(&fa, STDOUT_FILENO, p->log_path_.c_str(),
                                   O_WRONLY | O_CREAT | O_TRUNC, 0644);
  posix_spawn_file_actions_adddup2(&fa, STDOUT_FILENO, STDERR_FILENO);
  posix_spawn_file_actions_addopen(&fa, STDIN_FILENO, "/dev/null", O_RDONLY, 0);
  // sumo gets a process group of its own: Ctrl-C in a terminal signals the
  // whole foreground group, and sumo dying on it would end the bridge with a
  // broken TraCI connection instead of a clean stop. The bridge closes sumo
  // (and the destructor below reaps or kills it) when it stops.
  posix_spawnattr_t attr;
  posix_spawnattr_init(&attr);
  posix_spawnattr_setflags(&attr, POSIX_SPAWN_SETPGROUP);
  posix_spawnattr_setpgroup(&attr, 0);
  pid_t pid = -1;
  int rc = ::posix_spawnp(&pid, launch.binary.c_str(), &fa, &attr, argv.data(), environ);
  posix_spawnattr_destroy(&attr);
  posix_spawn_file_actions_destroy(&fa);
  if (rc != 0) {
    if (rc == ENOENT) {
      return Status::NotFound("`" + launch.binary +
                              "` was not found on PATH: install SUMO (Debian package `sumo`, "
                              "e.g. bash scripts/setup.sh --deps)");
    }
    return Status::Unavailable("cannot start `" + launch.binary + "`: " + std::strerror(rc));
  }
  p->pid_ = pid;
  auto deadline = std::chrono::steady_clock::now() +
                  std::chrono::milliseconds(static_cast<int>(launch.start_timeout_s * 1000));
  while (true) {
    if (!p->Alive()) {
      return Status::Unavailable("sumo " + p->exit_description() +
                                 " before accepting the TraCI connection:\n" + p->LogTail());
    }
    Result<std::unique_ptr<TraciClient>> c = TraciClient::Connect("127.0.0.1", *port);
    if (c.ok()) {
      p->client_ = std::move(*c);
      return p;
    }
    if (std::chrono::steady_clock::now() > deadline) {
      return Status::Unavailable("sumo did not accept a TraCI connection on port " +
                                 std::to_string(*port) + " within " +
                                 std::to_string(launch.start_timeout_s) + " s:\n" + p->LogTail());
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(30));
  }
}

bool SumoProcess::Alive() {
  if (pid_ < 0) return false;
  int status = 0;
  pid_t r = ::waitpid(pid_, &status, WNOHANG);
  if (r == 0) return true;
  if (r == pid_) {
    if (WIFEXITED(status)) {
      exit_ = "exited with code " + std::to_string(WEXITSTATUS(status));
    } else if (WIFSIGNALED(status)) {
      exit_ = "was killed by signal " + std::to_string(WTERMSIG(status));
    }
  } else {
    exit_ = "is gone";
  }
  pid_ = -1;
  return false;
}

void SumoProcess::Kill() {
  if (pid_ > 0) ::kill(pid_, SIGKILL);
}

std::string SumoProcess::LogTail(std::size_t max_chars) const {
  std::ifstream in(log_path_);
  std::stringstream ss;
  ss << in.rdbuf();
  std::string s = ss.str();
  if (s.size() > max_chars) s = "..." + s.substr(s.size() - max_chars);
  while (!s.empty() && (s.back() == '\n' || s.back() == '\r')) s.pop_back();
  return s;
}

SumoProcess::~SumoProcess() {
  if (client_ && client_->connected() && Alive()) client_->Close();
  client_.reset();
  if (pid_ > 0) {
    // Give sumo a moment to exit after close, then make sure.
    for (int i = 0; i < 50 && Alive(); ++i)
      std::this_thread::sleep_for(std::chrono::milliseconds(10));
    if (pid_ > 0) {
      ::kill(pid_, SIGKILL);
      while (::waitpid(pid_, nullptr, 0) < 0 && errno == EINTR) {
      }  // a signal (Ctrl-C) must not leave a zombie behind
    }
  }
  std::error_code ec;
  std::filesystem::remove(log_path_, ec);
}

}  // namespace scadas::sim
