// Faults at the agent's edges, one test each: a simulator peer sending garbage
// (telemetry and acknowledgements), an LLM endpoint that rate-limits, errors,
// times out, hangs up or sends truncated JSON, and a scene memory on a full
// disk (SQLite's page cap as a seam, and a real tmpfs filled to the last
// byte) or opened read-only. Each must give a clear message, a safe state (no
// actuation the driver did not confirm; the conversation goes on) and lose
// nothing already stored.
//
// Covered elsewhere, not repeated here: SUMO killed (sim_bridge_test
// DeadSumoMakesTheVehicleUnavailableAndActuatesNothing, demo_test
// KilledSumoEndsTheDemoWithAClearErrorAndNoActuation), a silent bridge
// (sim_bridge_test SilentBridgeIsUnavailable), a refused LLM connection
// (llm_backend_test UnreachableServerAnswersOnBoardWithoutWaitingEveryTurn),
// one SIGKILL of the writer (memory_test SigkillDuringWritesLosesNoAcknowledgedDecision;
// extended here to 100 kills at random points with PRAGMA integrity_check).
#include <fcntl.h>
#include <gtest/gtest.h>
#include <signal.h>
#include <sqlite3.h>
#include <stdlib.h>
#include <sys/mount.h>
#include <sys/wait.h>
#include <unistd.h>

#include <atomic>
#include <cerrno>
#include <chrono>
#include <cstring>
#include <ctime>
#include <filesystem>
#include <mutex>
#include <nlohmann/json.hpp>
#include <random>
#include <set>
#include <thread>
#include <zmq.hpp>
#include <zmq_addon.hpp>

#include "scadas/agent/agent.hpp"
#include "scadas/backends/local/local_modules.hpp"
#include "scadas/backends/openai/llm_backend.hpp"
#include "scadas/memory/scene_memory.hpp"
#include "scadas/model_server/chat_test_server.hpp"
#include "scadas/sim/sumo_vehicle.hpp"
#include "scadas/sim/virtual_vehicle.hpp"
#include "test_fixtures.hpp"

namespace scadas {
namespace {

namespace fs = std::filesystem;
using namespace std::chrono_literals;

using testing::DowntownTelemetry;
using testing::RainScene;

bool Contains(const std::string& s, const std::string& part) {
  return s.find(part) != std::string::npos;
}

std::string Notes(const TurnTrace& t) {
  std::string all;
  for (const std::string& n : t.notes) all += n + "\n";
  return all;
}

// ---- a simulator peer that sends garbage --------------------------------

// PUB + REP on loopback, like the bridge, publishing whatever the test sets
// and answering every command with whatever the test sets.
class FakeBridge {
 public:
  FakeBridge()
      : pub_endpoint_("tcp://127.0.0.1:" + std::to_string(*FreeLocalPort())),
        rep_endpoint_("tcp://127.0.0.1:" + std::to_string(*FreeLocalPort())),
        thread_([this] { Run(); }) {}
  ~FakeBridge() {
    stop_ = true;
    thread_.join();
  }
  void Publish(std::vector<std::string> parts) {
    std::lock_guard<std::mutex> l(mu_);
    parts_ = std::move(parts);
  }
  void Answer(std::string ack) {
    std::lock_guard<std::mutex> l(mu_);
    ack_ = std::move(ack);
  }
  int commands() const { return commands_; }
  SumoVehicleOptions VehicleOptions() const {
    SumoVehicleOptions o;
    o.telemetry_endpoint = pub_endpoint_;
    o.command_endpoint = rep_endpoint_;
    o.command_timeout_s = 0.5;
    o.stale_after_s = 0.5;
    return o;
  }

 private:
  void Run() {
    zmq::context_t ctx(1);
    zmq::socket_t pub(ctx, zmq::socket_type::pub);
    zmq::socket_t rep(ctx, zmq::socket_type::rep);
    pub.set(zmq::sockopt::linger, 0);
    rep.set(zmq::sockopt::linger, 0);
    pub.bind(pub_endpoint_);
    rep.bind(rep_endpoint_);
    while (!stop_) {
      std::vector<std::string> parts;
      std::string ack;
      {
        std::lock_guard<std::mutex> l(mu_);
        parts = parts_;
        ack = ack_;
      }
      // A live bridge stamps every message with CLOCK_MONOTONIC; so does this
      // one, or the vehicle would rightly call good telemetry stale.
      if (parts.size() == 2 && parts[0] == "telemetry") {
        auto j = nlohmann::json::parse(parts[1], nullptr, false);
        if (j.is_object() && j.contains("mono_time_s")) {
          timespec ts{};
          clock_gettime(CLOCK_MONOTONIC, &ts);
          j["mono_time_s"] = ts.tv_sec + ts.tv_nsec * 1e-9;
          parts[1] = j.dump();
        }
      }
      for (size_t i = 0; i < parts.size(); ++i) {
        pub.send(zmq::buffer(parts[i]),
                 i + 1 < parts.size() ? zmq::send_flags::sndmore : zmq::send_flags::dontwait);
      }
      zmq::message_t m;
      if (rep.recv(m, zmq::recv_flags::dontwait)) {
        ++commands_;
        rep.send(zmq::buffer(ack), zmq::send_flags::none);
      }
      std::this_thread::sleep_for(10ms);
    }
  }

  std::string pub_endpoint_, rep_endpoint_;
  std::mutex mu_;
  std::vector<std::string> parts_;
  std::string ack_ = "{}";
  std::atomic<bool> stop_{false};
  std::atomic<int> commands_{0};
  std::thread thread_;
};

const char* const kGoodTelemetry =
    R"({"mono_time_s":1,"sim_time_s":1,"valid":true,"speed_mph":42,"set_speed_mph":42,)"
    R"("speed_limit_mph":45,"road_type":"urban","edge":"e12","lane":0,"pos_m":10,"gap":2,)"
    R"("lane_keeping":true,"time_s":1})";

TEST(Faults, BridgeSendingGarbageTelemetryIsRefusedAndNothingActuates) {
  FakeBridge bridge;
  auto vehicle = SumoVehicle::Connect(bridge.VehicleOptions()).value();
  Agent agent(MakeLocalModules(), vehicle.get(), nullptr);
  const std::vector<std::vector<std::string>> garbage = {
      {"telemetry", "not json at all {"},
      {"telemetry", "[1,2,3]"},
      {"telemetry", R"({"valid":"yes","speed_mph":42})"},
      {"telemetry", R"({"valid":true,"speed_mph":"fast"})"},
      {"telemetry", R"({"valid":true,"gap":17})"},
      {"telemetry", R"({"valid":false,"error":12,"fatal":"very"})"},
      {"telemetry", std::string("\xff\xfe\x00\x01", 4)},
      {"telemetry"},
      {"telemetry", "{}", "{}", "{}"},
      {"weather", R"({"valid":true})"},
      {"frame", "{not json", "\xff\xd8"},
  };
  bool first = true;
  for (const auto& parts : garbage) {
    bridge.Publish(parts);
    std::this_thread::sleep_for(150ms);
    Result<Telemetry> t = vehicle->ReadTelemetry();
    ASSERT_FALSE(t.ok()) << parts[0] << " " << (parts.size() > 1 ? parts[1] : "");
    EXPECT_FALSE(t.status().message().empty());
    // The driver asks for a change and confirms it: the agent refuses to act on
    // state it cannot trust, and says so.
    TurnTrace ask = agent.RunTurn({"set speed to 30", RainScene(), std::nullopt});
    TurnTrace yes = agent.RunTurn({"yes", std::nullopt, std::nullopt});
    EXPECT_FALSE(yes.command.has_value()) << yes.response;
    EXPECT_FALSE(yes.response.empty());
    if (first) {
      EXPECT_TRUE(Contains(yes.response, "can't reach the car") ||
                  Contains(yes.response, "nothing waiting"))
          << yes.response;
      first = false;
    }
  }
  EXPECT_EQ(bridge.commands(), 0);  // no command ever reached the "vehicle"
  // The same link recovers as soon as the peer talks sense again.
  bridge.Publish({"telemetry", kGoodTelemetry});
  std::this_thread::sleep_for(150ms);
  Result<Telemetry> t = vehicle->ReadTelemetry();
  ASSERT_TRUE(t.ok()) << t.status().ToString();
  EXPECT_EQ(t->speed_limit_mph, 45);
}

TEST(Faults, GarbageAcknowledgementIsAFailedCommandNeverASuccess) {
  FakeBridge bridge;
  bridge.Publish({"telemetry", kGoodTelemetry});
  auto vehicle = SumoVehicle::Connect(bridge.VehicleOptions()).value();
  ASSERT_TRUE(vehicle->WaitFor([](const Telemetry&) { return true; }, 5).ok());
  Agent agent(MakeLocalModules(), vehicle.get(), nullptr);
  // Request ids count up from 1, one per command sent.
  const std::vector<std::string> acks = {
      "not json",
      "[]",
      R"({"id":"1","ok":true})",
      R"({"id":2,"ok":"true"})",
      R"({"id":999,"ok":true})",
      R"({"ok":true})",
      R"({"id":7,"ok":1})",
      R"({"id":8,"ok":false,"error":{"nested":"object"}})",
  };
  for (size_t i = 0; i < acks.size(); ++i) {
    bridge.Answer(acks[i]);
    TurnTrace ask = agent.RunTurn({"set speed to 30", RainScene(), std::nullopt});
    ASSERT_TRUE(ask.proposal.has_value()) << ask.response;
    TurnTrace yes = agent.RunTurn({"yes", std::nullopt, std::nullopt});
    ASSERT_TRUE(yes.command.has_value()) << acks[i] << ": " << yes.response;
    EXPECT_FALSE(yes.command->ok) << acks[i];
    EXPECT_FALSE(yes.command->error.empty()) << acks[i];
    EXPECT_TRUE(Contains(yes.response, "couldn't apply it")) << acks[i] << ": " << yes.response;
    EXPECT_FALSE(Contains(yes.response, "has been set")) << yes.response;
  }
  EXPECT_EQ(bridge.commands(), static_cast<int>(acks.size()));
  // The conversation goes on.
  TurnTrace status = agent.RunTurn({"what is my set speed", std::nullopt, std::nullopt});
  EXPECT_TRUE(Contains(status.response, "42")) << status.response;
}

// ---- an LLM endpoint that fails ------------------------------------------

enum class LlmFault { k429, k500, kTimeout, kTruncated, kHangUp };

std::string Name(LlmFault f) {
  switch (f) {
    case LlmFault::k429:
      return "RateLimited429";
    case LlmFault::k500:
      return "ServerError500";
    case LlmFault::kTimeout:
      return "Timeout";
    case LlmFault::kTruncated:
      return "TruncatedJson";
    case LlmFault::kHangUp:
      return "HangUp";
  }
  return "?";
}

class LlmFaults : public ::testing::TestWithParam<LlmFault> {};

TEST_P(LlmFaults, TurnsAreAnsweredOnBoardAndOnlyTheConfirmedProposalActs) {
  const LlmFault fault = GetParam();
  testing::ChatTestServer server([fault](const testing::ReceivedRequest&) {
    testing::CannedReply r;
    switch (fault) {
      case LlmFault::k429:
        r = testing::ErrorReply(429, "Rate limit reached for gpt-4o", "requests");
        r.headers.push_back({"Retry-After", "0"});
        break;
      case LlmFault::k500:
        r = testing::ErrorReply(500, "The server had an error", "server_error");
        break;
      case LlmFault::kTimeout:
        r = testing::TextReply("late");
        r.delay_s = 1.0;
        break;
      case LlmFault::kTruncated:
        r.status = 200;
        r.body =
            R"({"id":"chatcmpl-1","choices":[{"index":0,"message":{"role":"assistant","content":"{\"rep)";
        break;
      case LlmFault::kHangUp:
        r.hang_up = true;
        break;
    }
    return r;
  });
  OpenAiBackendOptions o;
  o.local_modules = MakeLocalModules;
  o.config.base_url = server.base_url();
  o.config.api_key = "test";
  o.config.sleep = [](double) {};
  o.config.max_retries = 1;
  o.config.timeout_ms = 300;
  auto backend = MakeOpenAiBackend(o);
  ASSERT_TRUE(backend.ok()) << backend.status().ToString();
  VirtualVehicle vehicle(DowntownTelemetry());
  Agent agent(std::move(backend->modules), &vehicle, nullptr);

  TurnTrace rec = agent.RunTurn({"recommend a safe speed", RainScene(), std::nullopt});
  EXPECT_TRUE(rec.fell_back);
  EXPECT_TRUE(Contains(rec.response, "I can't reach the model right now") ||
              Contains(rec.response, "The model's answer couldn't be used"))
      << rec.response;
  EXPECT_FALSE(Notes(rec).empty());
  EXPECT_FALSE(rec.command.has_value());
  ASSERT_TRUE(rec.proposal.has_value()) << rec.response;
  EXPECT_EQ(vehicle.ReadTelemetry()->set_speed_mph, 42);  // nothing acted yet

  TurnTrace other = agent.RunTurn({"what is the speed limit", std::nullopt, std::nullopt});
  EXPECT_FALSE(other.command.has_value());
  EXPECT_TRUE(Contains(other.response, "45")) << other.response;

  TurnTrace yes = agent.RunTurn({"yes", std::nullopt, std::nullopt});
  ASSERT_TRUE(yes.command.has_value()) << yes.response;
  EXPECT_TRUE(yes.command->ok);
  EXPECT_EQ(yes.command->call, *rec.proposal);
  EXPECT_EQ(vehicle.ReadTelemetry()->set_speed_mph, rec.proposal->arguments["speed"].get<double>());
}

INSTANTIATE_TEST_SUITE_P(Faults, LlmFaults,
                         ::testing::Values(LlmFault::k429, LlmFault::k500, LlmFault::kTimeout,
                                           LlmFault::kTruncated, LlmFault::kHangUp),
                         [](const ::testing::TestParamInfo<LlmFault>& p) { return Name(p.param); });

// ---- a scene memory that cannot write -----------------------------------

// PRAGMA integrity_check's answer ("ok" for a sound file), or why it could not run.
std::string IntegrityCheck(const std::string& db) {
  sqlite3* h = nullptr;
  if (sqlite3_open_v2(db.c_str(), &h, SQLITE_OPEN_READWRITE, nullptr) != SQLITE_OK) {
    std::string e = std::string("cannot open: ") + sqlite3_errmsg(h);
    sqlite3_close(h);
    return e;
  }
  std::string integrity;
  sqlite3_stmt* st = nullptr;
  if (sqlite3_prepare_v2(h, "PRAGMA integrity_check", -1, &st, nullptr) != SQLITE_OK) {
    integrity = std::string("cannot check: ") + sqlite3_errmsg(h);
  }
  while (st != nullptr && sqlite3_step(st) == SQLITE_ROW)
    integrity += reinterpret_cast<const char*>(sqlite3_column_text(st, 0));
  sqlite3_finalize(st);
  sqlite3_close(h);
  return integrity;
}

std::unique_ptr<SceneMemory> OpenMemory(const std::string& db, SceneMemoryOptions o = {}) {
  Result<std::unique_ptr<SceneMemory>> m = SceneMemory::Open(o, db);
  EXPECT_TRUE(m.ok()) << m.status().ToString();
  return m.ok() ? std::move(*m) : nullptr;
}

// One recommendation and its confirmation at a new place; returns the turns.
std::pair<TurnTrace, TurnTrace> RecommendAndConfirm(Agent& agent, VirtualVehicle& v, int place) {
  // A new place, and a set speed the recommendation will want to change.
  EXPECT_TRUE(
      v.Override({{"edge", "e" + std::to_string(place)}, {"pos_m", 10}, {"set_speed_mph", 45}})
          .ok());
  TurnTrace rec = agent.RunTurn({"recommend a safe speed", RainScene(), std::nullopt});
  TurnTrace yes = agent.RunTurn({"yes", std::nullopt, std::nullopt});
  return {rec, yes};
}

TEST(Faults, FullDiskKeepsTheConversationGoingAndLosesNoStoredRow) {
  testing::TempDir dir("scadas-fault");
  const std::string db = dir.file("memory.db");
  SceneMemoryOptions full;
  full.max_page_count = 24;  // a ~96 KiB disk
  MemoryStats last_ok;
  int full_turns = 0, confirmed_while_full = 0;
  {
    auto memory = OpenMemory(db, full);
    ASSERT_TRUE(memory);
    VirtualVehicle v(DowntownTelemetry());
    AgentOptions o;
    o.memory = memory.get();
    Agent agent(MakeLocalModules(), &v, nullptr, o);
    for (int place = 0; place < 400 && full_turns < 6; ++place) {
      auto [rec, yes] = RecommendAndConfirm(agent, v, place);
      std::string notes = Notes(rec) + Notes(yes);
      if (Contains(notes, "memory:")) {
        ++full_turns;
        EXPECT_TRUE(Contains(notes, "disk is full")) << notes;
      } else {
        last_ok = *memory->Stats();
      }
      // Whatever the disk does, the driver is answered and a confirmation acts.
      ASSERT_TRUE(rec.proposal.has_value()) << rec.response;
      ASSERT_TRUE(yes.command.has_value()) << yes.response;
      EXPECT_TRUE(yes.command->ok);
      EXPECT_EQ(yes.command->call, *rec.proposal);
      if (full_turns > 0) ++confirmed_while_full;
    }
    ASSERT_GT(full_turns, 0) << "the capped database never filled up";
    EXPECT_GT(confirmed_while_full, 0);
    EXPECT_GT(last_ok.confirmations, 3);
  }
  // Everything written before the disk filled is still there, intact.
  auto memory = OpenMemory(db);
  ASSERT_TRUE(memory);
  MemoryStats after = *memory->Stats();
  EXPECT_GE(after.scenes, last_ok.scenes);
  EXPECT_GE(after.recommendations, last_ok.recommendations);
  EXPECT_GE(after.confirmations, last_ok.confirmations);
  EXPECT_GE(after.commands, last_ok.commands);
  AuditFilter f;
  f.decided_only = true;
  Result<std::vector<AuditEntry>> rows = memory->Audit(f);
  ASSERT_TRUE(rows.ok());
  EXPECT_GE(static_cast<long long>(rows->size()), last_ok.confirmations);
}

TEST(Faults, ReadOnlyMemoryStillRecallsTheDriversValueAndChangesNothing) {
  testing::TempDir dir("scadas-fault");
  const std::string db = dir.file("memory.db");
  TurnTrace first_yes;
  {
    auto memory = OpenMemory(db);
    ASSERT_TRUE(memory);
    VirtualVehicle v(DowntownTelemetry());
    AgentOptions o;
    o.memory = memory.get();
    Agent agent(MakeLocalModules(), &v, nullptr, o);
    ASSERT_TRUE(v.Override({{"edge", "e7"}, {"pos_m", 10}}).ok());
    agent.RunTurn({"recommend a safe speed", RainScene(), std::nullopt});
    first_yes = agent.RunTurn({"make it 25 instead", std::nullopt, std::nullopt});
    ASSERT_TRUE(first_yes.command.has_value());
  }
  MemoryStats before = *OpenMemory(db)->Stats();
  {
    SceneMemoryOptions ro;
    ro.read_only = true;
    auto memory = OpenMemory(db, ro);
    ASSERT_TRUE(memory);
    VirtualVehicle v(DowntownTelemetry());
    AgentOptions o;
    o.memory = memory.get();
    Agent agent(MakeLocalModules(), &v, nullptr, o);
    ASSERT_TRUE(v.Override({{"edge", "e7"}, {"pos_m", 10}}).ok());
    TurnTrace rec = agent.RunTurn({"recommend a safe speed", RainScene(), std::nullopt});
    // Recall works: the revisit rule offers the driver's own 25.
    ASSERT_TRUE(rec.proposal.has_value()) << rec.response;
    EXPECT_EQ(rec.proposal->arguments["speed"], 25) << rec.response;
    EXPECT_TRUE(Contains(Notes(rec), "read-only")) << Notes(rec);
    TurnTrace yes = agent.RunTurn({"yes", std::nullopt, std::nullopt});
    ASSERT_TRUE(yes.command.has_value());
    EXPECT_TRUE(yes.command->ok);
    EXPECT_EQ(v.ReadTelemetry()->set_speed_mph, 25);
  }
  MemoryStats after = *OpenMemory(db)->Stats();
  EXPECT_EQ(after.scenes, before.scenes);
  EXPECT_EQ(after.recommendations, before.recommendations);
  EXPECT_EQ(after.confirmations, before.confirmations);
  EXPECT_EQ(after.commands, before.commands);
}

// ---- a real full disk: a small tmpfs under the memory -------------------

// A tmpfs of `bytes` mounted on a fresh directory for one test (what
// `mount -t tmpfs -o size=...` does), always unmounted and removed
// afterwards. Mounting needs root (CAP_SYS_ADMIN); reason() says why not.
class SmallTmpfs {
 public:
  explicit SmallTmpfs(long long bytes) {
    std::string tmpl = (fs::temp_directory_path() / "scadas-tmpfs-XXXXXX").string();
    if (mkdtemp(tmpl.data()) == nullptr) {
      reason_ = std::string("mkdtemp: ") + std::strerror(errno);
      return;
    }
    dir_ = tmpl;
    const std::string opts = "size=" + std::to_string(bytes) + ",mode=0700";
    if (mount("scadas-test", dir_.c_str(), "tmpfs", MS_NOSUID | MS_NODEV | MS_NOEXEC,
              opts.c_str()) != 0) {
      const int e = errno;
      reason_ = "cannot mount a tmpfs on " + dir_ + ": " + std::strerror(e) +
                (e == EPERM ? " (mounting needs root or CAP_SYS_ADMIN)" : "");
      return;
    }
    mounted_ = true;
  }
  ~SmallTmpfs() {
    // Lazily if something still holds a file there: no mount outlives the test.
    if (mounted_ && umount2(dir_.c_str(), 0) != 0) umount2(dir_.c_str(), MNT_DETACH);
    if (!dir_.empty()) rmdir(dir_.c_str());
  }
  SmallTmpfs(const SmallTmpfs&) = delete;
  SmallTmpfs& operator=(const SmallTmpfs&) = delete;

  bool mounted() const { return mounted_; }
  const std::string& reason() const { return reason_; }
  std::string file(const std::string& name) const { return dir_ + "/" + name; }

  // Writes `name` until not one byte more fits (ENOSPC); the bytes written.
  long long Fill(const std::string& name) const {
    int fd = open(file(name).c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0600);
    if (fd < 0) return -1;
    const std::string chunk(64 * 1024, 'x');
    long long total = 0;
    for (size_t n = chunk.size(); n > 0; n /= 2) {  // ever smaller writes for the last page
      for (ssize_t w; (w = write(fd, chunk.data(), n)) > 0;) total += w;
    }
    close(fd);
    return total;
  }

 private:
  std::string dir_, reason_;
  bool mounted_ = false;
};

// What the audit shows of the driver's decisions, comparable across opens.
std::set<std::string> DecisionRows(SceneMemory& memory) {
  AuditFilter f;
  f.decided_only = true;
  f.limit = 100000;
  std::set<std::string> rows;
  Result<std::vector<AuditEntry>> entries = memory.Audit(f);
  EXPECT_TRUE(entries.ok()) << entries.status().ToString();
  if (!entries.ok()) return rows;
  for (const AuditEntry& e : *entries) {
    rows.insert(std::to_string(e.recommendation_id) + " " + e.decision + " " +
                (e.final_mph ? std::to_string(*e.final_mph) : "-") +
                (e.executed ? " executed" : ""));
  }
  return rows;
}

// The memory database on a real file system that fills up (the test above
// uses SQLite's page cap as a seam). The safe state chosen: the driver's
// "yes" still acts on the proposal it answers, even when the decision
// cannot be stored. The confirmation, not the record of it, is what
// authorises a command, and refusing it would leave the car at a speed the
// driver just agreed was too fast for the road. What a failed write never
// does is act by itself: nothing runs without a yes, the unstored decision
// is not recalled later as the driver's choice, and the reply says it was not
// remembered.
TEST(Faults, RealFullFileSystemUnderTheMemoryKeepsTheCarSafeAndLosesNoStoredRow) {
  SmallTmpfs disk(8 << 20);
  if (!disk.mounted()) GTEST_SKIP() << disk.reason();
  const std::string db = disk.file("memory.db");
  VirtualVehicle v(DowntownTelemetry());
  // A recommendation and "yes" on the full disk: the proposal is made, the
  // yes applies exactly it, and when a write failed the driver hears why.
  auto full_turn = [&](Agent& agent, int place) {
    auto [rec, yes] = RecommendAndConfirm(agent, v, place);
    const std::string notes = Notes(rec) + Notes(yes);
    EXPECT_TRUE(rec.proposal.has_value()) << rec.response;
    EXPECT_FALSE(rec.command.has_value());
    EXPECT_TRUE(yes.command.has_value() && yes.command->ok) << yes.response;
    if (rec.proposal && yes.command) {
      EXPECT_EQ(yes.command->call, *rec.proposal);
      EXPECT_EQ(v.ReadTelemetry()->set_speed_mph, rec.proposal->arguments["speed"]);
    }
    if (!Contains(notes, "memory:")) return false;
    EXPECT_TRUE(Contains(notes, "disk is full")) << notes;
    EXPECT_TRUE(
        Contains(rec.response + yes.response, "couldn't save this in my memory: the disk is full"))
        << rec.response << " / " << yes.response;
    return true;
  };
  std::set<std::string> before;
  {
    auto memory = OpenMemory(db);
    ASSERT_TRUE(memory);
    AgentOptions o;
    o.memory = memory.get();
    Agent agent(MakeLocalModules(), &v, nullptr, o);
    for (int place = 0; place < 12; ++place) {
      auto [rec, yes] = RecommendAndConfirm(agent, v, place);
      ASSERT_FALSE(Contains(Notes(rec) + Notes(yes), "memory:")) << Notes(rec) << Notes(yes);
    }
    before = DecisionRows(*memory);
    ASSERT_EQ(before.size(), 12u);

    ASSERT_GT(disk.Fill("filler"), 0);
    int unsaved = 0;
    for (int place = 100; place < 400 && unsaved < 5; ++place) unsaved += full_turn(agent, place);
    ASSERT_GT(unsaved, 0) << "the file system never filled up";
    std::set<std::string> during = DecisionRows(*memory);
    for (const std::string& row : before) EXPECT_TRUE(during.count(row)) << "lost: " << row;
  }  // the agent stops on the full disk

  // Started again on the still-full disk: the memory opens, everything
  // stored is readable and sound, and the car is driven as before.
  EXPECT_EQ(IntegrityCheck(db), "ok");
  auto memory = OpenMemory(db);
  ASSERT_TRUE(memory);
  std::set<std::string> reopened = DecisionRows(*memory);
  for (const std::string& row : before) EXPECT_TRUE(reopened.count(row)) << "lost: " << row;
  AgentOptions o;
  o.memory = memory.get();
  Agent agent(MakeLocalModules(), &v, nullptr, o);
  EXPECT_TRUE(full_turn(agent, 450));

  // Space again: the same memory writes again, no restart needed.
  ASSERT_TRUE(fs::remove(disk.file("filler")));
  auto [rec, yes] = RecommendAndConfirm(agent, v, 500);
  EXPECT_FALSE(Contains(Notes(rec) + Notes(yes), "memory:")) << Notes(rec) << Notes(yes);
  EXPECT_FALSE(Contains(yes.response, "memory")) << yes.response;
  std::set<std::string> after = DecisionRows(*memory);
  EXPECT_EQ(after.size(), reopened.size() + 1);
  for (const std::string& row : reopened) EXPECT_TRUE(after.count(row)) << "lost: " << row;
  EXPECT_EQ(IntegrityCheck(db), "ok");
}

// The writer is SIGKILLed at a random point (between transactions or inside
// one) 100 times over one database: after every kill the file passes
// PRAGMA integrity_check and every decision the writer saw acknowledged is
// there.
TEST(SceneMemoryDurability, HundredSigkillsAtRandomPointsLoseNoAcknowledgedDecision) {
  testing::TempDir dir("scadas-fault");
  const std::string db = dir.file("memory.db");
  std::mt19937 rng(99);
  std::set<long long> acked;
  int kills = 0;
  for (int run = 0; run < 100; ++run) {
    int fds[2];
    ASSERT_EQ(pipe(fds), 0);
    const int acks_before_kill = static_cast<int>(rng() % 6);
    const int extra_us = static_cast<int>(rng() % 4000);
    pid_t child = fork();
    ASSERT_GE(child, 0);
    if (child == 0) {
      close(fds[0]);
      Result<std::unique_ptr<SceneMemory>> m = SceneMemory::Open({}, db);
      if (!m.ok()) _exit(3);
      long long ready = -1;  // opened: the parent starts the clock
      if (write(fds[1], &ready, sizeof ready) != sizeof ready) _exit(7);
      for (int i = 0;; ++i) {
        SceneObservation o;
        o.telemetry.edge = "r" + std::to_string(run) + "_" + std::to_string(i);
        o.facts = RainScene();
        Result<long long> scene = (*m)->RecordScene(o);
        if (!scene.ok()) _exit(4);
        Result<long long> rec = (*m)->RecordRecommendation(*scene, std::nullopt, 30, "");
        if (!rec.ok()) _exit(5);
        if (!(*m)->RecordDecision(*rec, DriverDecision::kAccepted, 30).ok()) _exit(6);
        long long id = *rec;  // acknowledged: RecordDecision returned ok
        if (write(fds[1], &id, sizeof id) != sizeof id) _exit(7);
      }
    }
    close(fds[1]);
    long long id = 0;
    ASSERT_EQ(read(fds[0], &id, sizeof id), static_cast<ssize_t>(sizeof id));
    for (int i = 0; i < acks_before_kill && read(fds[0], &id, sizeof id) == sizeof id; ++i) {
      acked.insert(id);
    }
    std::this_thread::sleep_for(std::chrono::microseconds(extra_us));
    kill(child, SIGKILL);
    // Acknowledgements already in the pipe were seen by the writer before it died.
    while (read(fds[0], &id, sizeof id) == sizeof id) acked.insert(id);
    close(fds[0]);
    int status = 0;
    waitpid(child, &status, 0);
    ASSERT_TRUE(WIFSIGNALED(status)) << "writer exited with " << WEXITSTATUS(status);
    ++kills;

    EXPECT_EQ(IntegrityCheck(db), "ok") << "after kill " << kills;
    sqlite3* h = nullptr;
    ASSERT_EQ(sqlite3_open_v2(db.c_str(), &h, SQLITE_OPEN_READWRITE, nullptr), SQLITE_OK);
    sqlite3_stmt* st = nullptr;
    std::set<long long> stored;
    ASSERT_EQ(
        sqlite3_prepare_v2(h, "SELECT recommendation_id FROM confirmations", -1, &st, nullptr),
        SQLITE_OK);
    while (sqlite3_step(st) == SQLITE_ROW) stored.insert(sqlite3_column_int64(st, 0));
    sqlite3_finalize(st);
    sqlite3_close(h);
    for (long long a : acked)
      ASSERT_TRUE(stored.count(a)) << "lost decision " << a << " after kill " << kills;
  }
  EXPECT_EQ(kills, 100);
  EXPECT_GT(acked.size(), 100u);
  // And the store opens normally afterwards, with its index caught up.
  auto memory = OpenMemory(db);
  ASSERT_TRUE(memory);
  MemoryStats s = *memory->Stats();
  EXPECT_GE(s.confirmations, static_cast<long long>(acked.size()));
  EXPECT_EQ(s.index_rows, s.scenes);
}

}  // namespace
}  // namespace scadas
