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

#include <bit>
#include <cerrno>
#include <chrono>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <thread>

#include "traci_constants.hpp"

extern char** environ;

namespace scadas::sim {

namespace {

// Big-endian encoding of the TraCI wire types.
class Writer {
 public:
  void U8(int v) { s_.push_back(static_cast<char>(v & 0xFF)); }
  void I32(std::int32_t v) {
    auto u = static_cast<std::uint32_t>(v);
    for (int i = 3; i >= 0; --i) s_.push_back(static_cast<char>((u >> (8 * i)) & 0xFF));
  }
  void F64(double v) {
    auto u = std::bit_cast<std::uint64_t>(v);
    for (int i = 7; i >= 0; --i) s_.push_back(static_cast<char>((u >> (8 * i)) & 0xFF));
  }
  void Str(const std::string& v) {
    I32(static_cast<std::int32_t>(v.size()));
    s_ += v;
  }
  std::string& str() { return s_; }

 private:
  std::string s_;
};

class Reader {
 public:
  explicit Reader(const std::string& s) : s_(s) {}
  bool U8(int* v) {
    if (p_ + 1 > s_.size()) return false;
    *v = static_cast<unsigned char>(s_[p_++]);
    return true;
  }
  bool I32(std::int32_t* v) {
    if (p_ + 4 > s_.size()) return false;
    std::uint32_t u = 0;
    for (int i = 0; i < 4; ++i) u = (u << 8) | static_cast<unsigned char>(s_[p_++]);
    *v = static_cast<std::int32_t>(u);
    return true;
  }
  bool F64(double* v) {
    if (p_ + 8 > s_.size()) return false;
    std::uint64_t u = 0;
    for (int i = 0; i < 8; ++i) u = (u << 8) | static_cast<unsigned char>(s_[p_++]);
    *v = std::bit_cast<double>(u);
    return true;
  }
  bool Str(std::string* v) {
    std::int32_t n = 0;
    if (!I32(&n) || n < 0 || p_ + static_cast<std::size_t>(n) > s_.size()) return false;
    v->assign(s_, p_, static_cast<std::size_t>(n));
    p_ += static_cast<std::size_t>(n);
    return true;
  }
  bool Skip(std::size_t n) {
    if (p_ + n > s_.size()) return false;
    p_ += n;
    return true;
  }
  std::size_t pos() const { return p_; }
  std::string Rest() const { return s_.substr(p_); }

 private:
  const std::string& s_;
  std::size_t p_ = 0;
};

// Prefixes a command with its length (short or extended form).
std::string Command(int id, const std::string& payload) {
  Writer w;
  if (payload.size() + 2 <= 255) {
    w.U8(static_cast<int>(payload.size() + 2));
  } else {
    w.U8(0);
    w.I32(static_cast<std::int32_t>(payload.size() + 6));
  }
  w.U8(id);
  w.str() += payload;
  return w.str();
}

// Reads a command header: returns false when malformed; *len is the content
// length after the id.
bool CommandHeader(Reader& r, int* id, std::size_t* content) {
  int len = 0;
  if (!r.U8(&len)) return false;
  std::size_t header = 2;
  std::size_t total = static_cast<std::size_t>(len);
  if (len == 0) {
    std::int32_t l = 0;
    if (!r.I32(&l) || l < 6) return false;
    total = static_cast<std::size_t>(l);
    header = 6;
  }
  if (total < header || !r.U8(id)) return false;
  *content = total - header;
  return true;
}

Status Malformed(const char* what) {
  return Status::Internal(std::string("malformed TraCI reply: ") + what);
}

}  // namespace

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

Result<std::string> TraciClient::Exchange(int cmd, const std::string& payload) {
  if (fd_ < 0) return Status::Unavailable("the TraCI connection to SUMO is closed");
  std::string body = Command(cmd, payload);
  Writer msg;
  msg.I32(static_cast<std::int32_t>(body.size() + 4));
  msg.str() += body;
  const std::string& out = msg.str();
  std::size_t sent = 0;
  while (sent < out.size()) {
    ssize_t n = ::send(fd_, out.data() + sent, out.size() - sent, MSG_NOSIGNAL);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) return Broken(std::string("send: ") + std::strerror(errno));
    sent += static_cast<std::size_t>(n);
  }
  auto read_exact = [this](std::size_t n, std::string* into) -> Status {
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
  };
  std::string head;
  if (Status s = read_exact(4, &head); !s.ok()) return s;
  std::int32_t total = 0;
  Reader hr(head);
  hr.I32(&total);
  if (total < 4 || total > (64 << 20)) return Malformed("bad message length");
  std::string rest;
  if (Status s = read_exact(static_cast<std::size_t>(total - 4), &rest); !s.ok()) return s;

  Reader r(rest);
  int id = 0, result = 0;
  std::size_t content = 0;
  std::string description;
  if (!CommandHeader(r, &id, &content) || !r.U8(&result) || !r.Str(&description)) {
    return Malformed("status");
  }
  if (id != cmd) return Malformed("status for another command");
  if (result == traci::kResultNotImplemented) {
    return Status::Unimplemented("SUMO does not implement TraCI command " + std::to_string(cmd) +
                                 ": " + description);
  }
  if (result != traci::kResultOk) return Status::InvalidArgument("SUMO: " + description);
  return r.Rest();
}

Result<std::string> TraciClient::Get(int cmd, int response, int variable, const std::string& id,
                                     const std::string& extra) {
  Writer w;
  w.U8(variable);
  w.Str(id);
  w.str() += extra;
  Result<std::string> reply = Exchange(cmd, w.str());
  if (!reply.ok()) return reply.status();
  Reader r(*reply);
  int rid = 0, var = 0;
  std::size_t content = 0;
  std::string oid;
  if (!CommandHeader(r, &rid, &content) || !r.U8(&var) || !r.Str(&oid)) {
    return Malformed("get response");
  }
  if (rid != response || var != variable || oid != id) return Malformed("unexpected get response");
  return r.Rest();
}

Result<TraciClient::Version> TraciClient::GetVersion() {
  Result<std::string> reply = Exchange(traci::kCmdGetVersion, "");
  if (!reply.ok()) return reply.status();
  Reader r(*reply);
  int id = 0;
  std::size_t content = 0;
  std::int32_t api = 0;
  Version v;
  if (!CommandHeader(r, &id, &content) || !r.I32(&api) || !r.Str(&v.sumo)) {
    return Malformed("version");
  }
  v.api = api;
  return v;
}

Status TraciClient::SimulationStep(double target_s) {
  Writer w;
  w.F64(target_s);
  Result<std::string> reply = Exchange(traci::kCmdSimStep, w.str());
  return reply.ok() ? Status::Ok() : reply.status();
}

namespace {
Result<double> AsDouble(const Result<std::string>& v) {
  if (!v.ok()) return v.status();
  Reader r(*v);
  int type = 0;
  double d = 0;
  if (!r.U8(&type) || type != traci::kTypeDouble || !r.F64(&d)) return Malformed("double");
  return d;
}
}  // namespace

Result<double> TraciClient::GetTime() {
  return AsDouble(Get(traci::kCmdGetSimVariable, traci::kResponseGetSimVariable, traci::kTime, ""));
}

Result<std::vector<std::string>> TraciClient::GetVehicleIds() {
  Result<std::string> v =
      Get(traci::kCmdGetVehicleVariable, traci::kResponseGetVehicleVariable, traci::kIdList, "");
  if (!v.ok()) return v.status();
  Reader r(*v);
  int type = 0;
  std::int32_t n = 0;
  if (!r.U8(&type) || type != traci::kTypeStringList || !r.I32(&n) || n < 0) {
    return Malformed("id list");
  }
  std::vector<std::string> ids(static_cast<std::size_t>(n));
  for (auto& s : ids) {
    if (!r.Str(&s)) return Malformed("id list entry");
  }
  return ids;
}

Result<double> TraciClient::GetVehicleDouble(int variable, const std::string& id) {
  return AsDouble(
      Get(traci::kCmdGetVehicleVariable, traci::kResponseGetVehicleVariable, variable, id));
}

Result<int> TraciClient::GetVehicleInt(int variable, const std::string& id) {
  Result<std::string> v =
      Get(traci::kCmdGetVehicleVariable, traci::kResponseGetVehicleVariable, variable, id);
  if (!v.ok()) return v.status();
  Reader r(*v);
  int type = 0;
  std::int32_t i = 0;
  if (!r.U8(&type) || type != traci::kTypeInteger || !r.I32(&i)) return Malformed("int");
  return static_cast<int>(i);
}

Result<std::string> TraciClient::GetVehicleString(int variable, const std::string& id) {
  Result<std::string> v =
      Get(traci::kCmdGetVehicleVariable, traci::kResponseGetVehicleVariable, variable, id);
  if (!v.ok()) return v.status();
  Reader r(*v);
  int type = 0;
  std::string s;
  if (!r.U8(&type) || type != traci::kTypeString || !r.Str(&s)) return Malformed("string");
  return s;
}

Result<Position2D> TraciClient::GetVehiclePosition(const std::string& id) {
  Result<std::string> v =
      Get(traci::kCmdGetVehicleVariable, traci::kResponseGetVehicleVariable, traci::kPosition, id);
  if (!v.ok()) return v.status();
  Reader r(*v);
  int type = 0;
  Position2D p;
  if (!r.U8(&type) || type != traci::kTypePosition2D || !r.F64(&p.x) || !r.F64(&p.y)) {
    return Malformed("position");
  }
  return p;
}

Result<std::optional<Leader>> TraciClient::GetLeader(const std::string& id, double lookahead_m) {
  Writer extra;
  extra.U8(traci::kTypeDouble);
  extra.F64(lookahead_m);
  Result<std::string> v = Get(traci::kCmdGetVehicleVariable, traci::kResponseGetVehicleVariable,
                              traci::kLeader, id, extra.str());
  if (!v.ok()) return v.status();
  Reader r(*v);
  int type = 0, t1 = 0, t2 = 0;
  std::int32_t n = 0;
  Leader l;
  if (!r.U8(&type) || type != traci::kTypeCompound || !r.I32(&n) || n != 2 || !r.U8(&t1) ||
      t1 != traci::kTypeString || !r.Str(&l.id) || !r.U8(&t2) || t2 != traci::kTypeDouble ||
      !r.F64(&l.gap_m)) {
    return Malformed("leader");
  }
  if (l.id.empty()) return std::optional<Leader>();
  return std::optional<Leader>(l);
}

Result<double> TraciClient::GetLaneMaxSpeed(const std::string& lane_id) {
  return AsDouble(
      Get(traci::kCmdGetLaneVariable, traci::kResponseGetLaneVariable, traci::kMaxSpeed, lane_id));
}

Status TraciClient::SetVehicleDouble(int variable, const std::string& id, double value) {
  Writer w;
  w.U8(variable);
  w.Str(id);
  w.U8(traci::kTypeDouble);
  w.F64(value);
  Result<std::string> r = Exchange(traci::kCmdSetVehicleVariable, w.str());
  return r.ok() ? Status::Ok() : r.status();
}

Status TraciClient::SetVehicleInt(int variable, const std::string& id, int value) {
  Writer w;
  w.U8(variable);
  w.Str(id);
  w.U8(traci::kTypeInteger);
  w.I32(value);
  Result<std::string> r = Exchange(traci::kCmdSetVehicleVariable, w.str());
  return r.ok() ? Status::Ok() : r.status();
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

Status TraciClient::Close() {
  if (fd_ < 0) return Status::FailedPrecondition("already closed");
  Result<std::string> r = Exchange(traci::kCmdClose, "");
  if (fd_ >= 0) ::close(fd_);
  fd_ = -1;
  return r.ok() ? Status::Ok() : r.status();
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
