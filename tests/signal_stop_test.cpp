// Every long-running command (sim, serve, demo, chat attached to a bridge)
// stops cleanly on SIGINT and SIGTERM: exit 0, its final output, and no sumo
// it started left running. The real binary, real signals, real SUMO.
// SIGINT goes to the command's whole process group, as Ctrl-C in a terminal
// does; SIGTERM to its pid only, as `kill` does.
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <optional>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "scadas/core/realdata.hpp"
#include "scadas/sim/sim_bridge.hpp"

namespace scadas {
namespace {

namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;

std::string ReadAll(const fs::path& p) {
  std::ifstream in(p);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

// Field `n` (1-based, as in proc(5)) of /proc/PID/stat; "" when gone.
std::string ProcStat(pid_t pid, int n) {
  std::string line = ReadAll("/proc/" + std::to_string(pid) + "/stat");
  auto close = line.rfind(')');
  if (close == std::string::npos) return "";
  if (n == 2) return line.substr(line.find('(') + 1, close - line.find('(') - 1);
  std::istringstream rest(line.substr(close + 2));
  std::string field;
  for (int i = 3; i <= n && rest >> field; ++i) {
  }
  return field;
}

bool Running(pid_t pid) {
  std::string state = ProcStat(pid, 3);
  return !state.empty() && state != "Z";
}

// The sumo processes `parent` started.
std::vector<pid_t> SumoChildren(pid_t parent) {
  std::vector<pid_t> out;
  for (const auto& e : fs::directory_iterator("/proc")) {
    const std::string name = e.path().filename().string();
    if (name.find_first_not_of("0123456789") != std::string::npos) continue;
    pid_t pid = std::stoi(name);
    if (ProcStat(pid, 4) == std::to_string(parent) && ProcStat(pid, 2).rfind("sumo", 0) == 0) {
      out.push_back(pid);
    }
  }
  return out;
}

// A scadas command in a process group of its own (the terminal's foreground
// job), stdout and stderr in files, stdin an open pipe nobody writes to.
class Command {
 public:
  explicit Command(std::vector<std::string> args) {
    dir_ = fs::temp_directory_path() /
           ("scadas-signal-" + std::to_string(getpid()) + "-" + std::to_string(counter_++));
    fs::create_directories(dir_);
    args.insert(args.begin(), SCADAS_BINARY);
    int in[2];
    if (pipe(in) != 0) return;
    pid_ = fork();
    if (pid_ == 0) {
      setpgid(0, 0);
      dup2(in[0], STDIN_FILENO);
      close(in[0]);
      close(in[1]);
      if (!freopen((dir_ / "out").c_str(), "w", stdout) ||
          !freopen((dir_ / "err").c_str(), "w", stderr)) {
        _exit(126);
      }
      std::vector<char*> argv;
      for (auto& a : args) argv.push_back(a.data());
      argv.push_back(nullptr);
      execv(argv[0], argv.data());
      _exit(127);
    }
    setpgid(pid_, pid_);  // no race with the child's own call
    close(in[0]);
    stdin_ = in[1];
  }
  ~Command() {
    if (pid_ > 0 && exit_ == kRunning) {
      kill(-pid_, SIGKILL);
      waitpid(pid_, nullptr, 0);
    }
    for (pid_t s : sumo_) kill(s, SIGKILL);
    if (stdin_ >= 0) close(stdin_);
    std::error_code ignored;
    fs::remove_all(dir_, ignored);
  }

  pid_t pid() const { return pid_; }
  std::string out() const { return ReadAll(dir_ / "out"); }
  std::string err() const { return ReadAll(dir_ / "err"); }

  // Waits until `text` is in stdout or stderr; false after `seconds` or when
  // the command ended first.
  bool WaitForOutput(const std::string& text, double seconds) {
    const auto until = Clock::now() + std::chrono::duration<double>(seconds);
    while (Clock::now() < until) {
      if (out().find(text) != std::string::npos || err().find(text) != std::string::npos)
        return true;
      if (waitpid(pid_, &status_, WNOHANG) == pid_) {
        exit_ = Decode(status_);
        return false;
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(50));
    }
    return false;
  }

  // Remembers the sumo it runs now, to check it is gone afterwards.
  std::vector<pid_t> NoteSumo() {
    sumo_ = SumoChildren(pid_);
    return sumo_;
  }

  // SIGINT: to the process group (Ctrl-C); SIGTERM: to the pid.
  void Signal(int sig) { kill(sig == SIGINT ? -pid_ : pid_, sig); }

  // Exit code (128 + signal when killed by one); kRunning after `seconds`.
  int Wait(double seconds) {
    if (exit_ != kRunning) return exit_;
    const auto until = Clock::now() + std::chrono::duration<double>(seconds);
    while (Clock::now() < until) {
      if (waitpid(pid_, &status_, WNOHANG) == pid_) return exit_ = Decode(status_);
      std::this_thread::sleep_for(std::chrono::milliseconds(20));
    }
    return kRunning;
  }

  // Whether any sumo noted before is still running, a moment after the exit.
  bool SumoLeft() const {
    for (int i = 0; i < 50; ++i) {
      bool any = false;
      for (pid_t s : sumo_) any = any || Running(s);
      if (!any) return false;
      std::this_thread::sleep_for(std::chrono::milliseconds(20));
    }
    return true;
  }

  static constexpr int kRunning = -1000;

 private:
  static int Decode(int status) {
    return WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
  }
  static inline int counter_ = 0;
  fs::path dir_;
  pid_t pid_ = -1;
  int stdin_ = -1;
  int status_ = 0;
  int exit_ = kRunning;
  std::vector<pid_t> sumo_;
};

std::vector<std::string> BridgePorts() {
  return {"--pub", "tcp://127.0.0.1:" + std::to_string(*FreeLocalPort()), "--rep",
          "tcp://127.0.0.1:" + std::to_string(*FreeLocalPort())};
}

const char* Name(int sig) { return sig == SIGINT ? "SIGINT" : "SIGTERM"; }

// `scadas sim` until stopped by `sig` after `run_s` wall seconds of driving:
// the rates line, exit 0, its sumo gone.
void ExpectSimStops(std::vector<std::string> args, int sig) {
  std::vector<std::string> ports = BridgePorts();
  args.insert(args.begin(), "sim");
  args.insert(args.end(), ports.begin(), ports.end());
  Command c(args);
  ASSERT_TRUE(c.WaitForOutput("(Ctrl-C stops)", 30)) << c.err();
  ASSERT_EQ(c.NoteSumo().size(), 1u) << "no sumo child of scadas sim";
  // Long enough for the ego to enter and the bridge to wait between steps
  // (the paced wait is where the signal used to abort it).
  std::this_thread::sleep_for(std::chrono::milliseconds(1500));
  c.Signal(sig);
  int rc = c.Wait(30);
  EXPECT_EQ(rc, 0) << Name(sig) << "\nstderr: " << c.err();
  EXPECT_NE(c.out().find("telemetry ("), std::string::npos) << "no rates line: " << c.out();
  EXPECT_NE(c.err().find(std::string("stopped by ") + Name(sig)), std::string::npos) << c.err();
  EXPECT_FALSE(c.SumoLeft()) << "sumo is still running after scadas sim ended";
}

TEST(SignalStop, SimBuiltInScenarioStopsOnSigintAndSigterm) {
  for (int sig : {SIGINT, SIGTERM}) {
    SCOPED_TRACE(Name(sig));
    ExpectSimStops({"--scenario", "highway", "--pace", "2"}, sig);
  }
}

TEST(SignalStop, SimForeignScenariosStopOnSigint) {
  std::optional<fs::path> realdata = RealDataDir();
  if (!realdata) GTEST_SKIP() << kNoRealData;
  const std::string root = (*realdata / "sumo").string();
  const std::vector<std::pair<std::string, std::string>> foreign = {
      {root + "/circles_official/circles.sumocfg", "carflow.0"},
      {root + "/quickstart/quickstart.sumocfg", "veh0"}};
  int ran = 0;
  for (const auto& [cfg, ego] : foreign) {
    if (!fs::exists(cfg)) continue;
    SCOPED_TRACE(cfg);
    ExpectSimStops({"--sumocfg", cfg, "--ego", ego, "--pace", "2"}, SIGINT);
    ++ran;
  }
  if (ran == 0) GTEST_SKIP() << "no foreign SUMO scenario under " << root;
}

TEST(SignalStop, ServeOnTheSimulatorStopsOnSigintAndSigterm) {
  for (int sig : {SIGINT, SIGTERM}) {
    SCOPED_TRACE(Name(sig));
    Command c({"serve", "--port", "0", "--no-memory", "--scenario", "downtown", "--pace", "2"});
    ASSERT_TRUE(c.WaitForOutput("listening on http://", 90)) << c.err();
    ASSERT_EQ(c.NoteSumo().size(), 1u);
    std::this_thread::sleep_for(std::chrono::milliseconds(500));
    c.Signal(sig);
    EXPECT_EQ(c.Wait(30), 0) << c.err();
    EXPECT_NE(c.err().find("scadas serve: stopped"), std::string::npos) << c.err();
    EXPECT_FALSE(c.SumoLeft());
  }
}

TEST(SignalStop, DemoStopsOnSigintAndSigtermWithTheSummarySoFar) {
  for (int sig : {SIGINT, SIGTERM}) {
    SCOPED_TRACE(Name(sig));
    Command c({"demo", "--laps", "3", "--pace", "10"});
    ASSERT_TRUE(c.WaitForOutput("[lap 1/3]", 60)) << c.err();
    ASSERT_EQ(c.NoteSumo().size(), 1u);
    c.Signal(sig);
    EXPECT_EQ(c.Wait(30), 0) << c.err();
    EXPECT_NE(c.out().find("summary: "), std::string::npos) << c.out();
    EXPECT_NE(c.err().find(std::string("scadas demo: stopped by ") + Name(sig)), std::string::npos)
        << c.err();
    EXPECT_FALSE(c.SumoLeft());
  }
}

TEST(SignalStop, ChatAttachedToABridgeStopsOnSigintAndSigterm) {
  std::vector<std::string> ports = BridgePorts();
  std::vector<std::string> sim_args = {"sim", "--scenario", "highway", "--pace", "2"};
  sim_args.insert(sim_args.end(), ports.begin(), ports.end());
  Command sim(sim_args);
  ASSERT_TRUE(sim.WaitForOutput("(Ctrl-C stops)", 30)) << sim.err();
  for (int sig : {SIGINT, SIGTERM}) {
    SCOPED_TRACE(Name(sig));
    std::vector<std::string> chat_args = {"chat"};
    chat_args.insert(chat_args.end(), ports.begin(), ports.end());
    Command chat(chat_args);
    // Attached, reading stdin: no line comes, the signal must end the wait.
    std::this_thread::sleep_for(std::chrono::milliseconds(2500));
    ASSERT_EQ(chat.Wait(0), Command::kRunning) << chat.err();
    chat.Signal(sig);
    EXPECT_EQ(chat.Wait(15), 0) << chat.err();
    EXPECT_NE(chat.err().find(std::string("scadas chat: stopped by ") + Name(sig)),
              std::string::npos)
        << chat.err();
  }
  sim.NoteSumo();
  sim.Signal(SIGINT);
  EXPECT_EQ(sim.Wait(30), 0) << sim.err();
  EXPECT_FALSE(sim.SumoLeft());
}

// A car back online whose fleet does not answer: `fleet sync` keeps trying
// until its timeout, and Ctrl-C ends it at once with the tally of what waits.
TEST(SignalStop, FleetSyncStopsOnSigintAndSaysWhatWaits) {
  const fs::path memory =
      fs::temp_directory_path() / ("scadas-signal-sync-" + std::to_string(getpid()) + ".db");
  Command replay(
      {"--memory", memory.string(), "replay", SCADAS_SOURCE_DIR "/data/sessions/demo.jsonl"});
  ASSERT_EQ(replay.Wait(60), 0) << replay.err();
  Command sync({"--memory", memory.string(), "--fleet",
                "postgresql://car@127.0.0.1:" + std::to_string(*FreeLocalPort()) + "/fleet",
                "fleet", "sync", "--timeout", "60"});
  ASSERT_TRUE(sync.WaitForOutput("retrying in the background", 20)) << sync.err();
  sync.Signal(SIGINT);
  EXPECT_EQ(sync.Wait(10), 1) << "not all rows got through\n" << sync.err();
  EXPECT_NE(sync.err().find("scadas fleet sync: stopped by SIGINT"), std::string::npos)
      << sync.err();
  EXPECT_NE(sync.out().find("waiting"), std::string::npos) << sync.out();
  EXPECT_EQ(sync.out().find(", 0 waiting"), std::string::npos) << sync.out();
  std::error_code ignored;
  for (const char* suffix : {"", "-wal", "-shm", ".faiss"}) {
    fs::remove(memory.string() + suffix, ignored);
  }
}

}  // namespace
}  // namespace scadas
