// scadas serve under load (issue 9): 50 WebSocket pages on loopback sending
// turns for 30 s to one server whose agent keeps a scene memory. The pages
// share the one conversation (server.hpp), so each checks that the reply it
// counts is the one to its own words. SCADAS_LOAD_SECONDS shortens the run
// for a quick look; CTest runs the full 30 s (label "load").
#include <spdlog/spdlog.h>
#include <unistd.h>

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <thread>

#include "server_fixture.hpp"

namespace {

using namespace scadas;
using namespace scadas::test;

double LoadSeconds() {
  const char* s = std::getenv("SCADAS_LOAD_SECONDS");
  return s != nullptr && std::atof(s) > 0 ? std::atof(s) : 30;
}

class ServerLoadTest : public ServerTest {
 protected:
  void SetUp() override {
    spdlog::set_level(spdlog::level::warn);  // not a log line per command
    dir_ = std::filesystem::temp_directory_path() /
           ("scadas_server_load_test_" + std::to_string(::getpid()));
    std::filesystem::remove_all(dir_);
    std::filesystem::create_directories(dir_);
    SceneMemoryOptions mo;
    Result<std::unique_ptr<SceneMemory>> m = SceneMemory::Open(mo, (dir_ / "memory.db").string());
    ASSERT_TRUE(m.ok()) << m.status().ToString();
    memory_ = std::move(*m);
  }
  void TearDown() override {
    ServerTest::TearDown();
    memory_.reset();
    std::filesystem::remove_all(dir_);
  }
  std::filesystem::path dir_;
  std::unique_ptr<SceneMemory> memory_;
};

TEST_F(ServerLoadTest, FiftyPagesSendingTurnsGetTheirOwnRepliesWithNoErrorOrDrop) {
  StartServer({}, memory_.get());
  ServerLoadOptions lo;
  lo.port = port_;
  lo.clients = 50;
  lo.seconds = LoadSeconds();
  Result<ServerLoadResult> r = RunServerLoad(lo);
  ASSERT_TRUE(r.ok()) << r.status().ToString();
  std::printf(
      "serve load: %d clients, %ld turns in %.1f s (%.0f/s), %ld errors, %ld dropped; "
      "turn latency p50 %.1f ms, p99 %.1f ms, max %.1f ms (agent p99 %.2f ms)\n",
      r->clients, r->turns, r->seconds, r->turns_per_s, r->errors, r->dropped, r->p50_ms, r->p99_ms,
      r->max_ms, r->server_p99_ms);
  RecordProperty("turns", std::to_string(r->turns));
  RecordProperty("p99_ms", std::to_string(r->p99_ms));
  std::string errors;
  for (const std::string& e : r->first_errors) errors += "\n  " + e;
  EXPECT_EQ(r->clients, 50);
  EXPECT_EQ(r->errors, 0) << errors;
  EXPECT_EQ(r->dropped, 0) << errors;
  EXPECT_GE(r->turns, 50 * 5) << "every page should get several turns in";
  EXPECT_GT(r->p99_ms, 0);

  // The server ran exactly the turns the pages counted: none lost, none twice.
  json state = Get("/api/state").Json();
  EXPECT_EQ(state["turns"], r->turns) << state.dump().substr(0, 300);
  // And it still serves a page normally afterwards.
  WsClient after(port_);
  ASSERT_FALSE(after.NextOf("hello").is_null());
  after.SendJson({{"type", "utterance"}, {"text", kAsk}, {"id", "after"}});
  json t = after.NextOf("turn");
  ASSERT_FALSE(t.is_null());
  EXPECT_EQ(t["id"], "after");
}

// A run stops at its turn limit long before its time is up.
TEST_F(ServerLoadTest, TheRunIsBoundedByTheTurnLimitAndRefusesBadOptions) {
  StartServer({}, memory_.get());
  ServerLoadOptions lo;
  lo.port = port_;
  lo.clients = 4;
  lo.seconds = 60;
  lo.max_turns_per_client = 5;
  Result<ServerLoadResult> r = RunServerLoad(lo);
  ASSERT_TRUE(r.ok()) << r.status().ToString();
  EXPECT_EQ(r->turns, 20);
  EXPECT_EQ(r->errors, 0);
  EXPECT_LT(r->seconds, 30);
  lo.clients = 0;
  EXPECT_EQ(RunServerLoad(lo).status().code(), Status::Code::kInvalidArgument);
  lo.clients = 1;
  lo.port = 0;
  EXPECT_EQ(RunServerLoad(lo).status().code(), Status::Code::kInvalidArgument);
}

// A reply is not held back behind the telemetry sent just before it (Nagle
// waiting for the page's delayed ACK made every turn take 40 ms or more).
TEST_F(ServerLoadTest, OnePagesRepliesComeAtOnceNotAfterADelayedAck) {
  StartServer();  // no memory: the turn itself takes well under a millisecond
  ServerLoadOptions lo;
  lo.port = port_;
  lo.clients = 1;
  lo.seconds = 10;
  lo.max_turns_per_client = 50;
  Result<ServerLoadResult> r = RunServerLoad(lo);
  ASSERT_TRUE(r.ok());
  EXPECT_EQ(r->turns, 50);
  EXPECT_LT(r->p50_ms, 20) << "agent p50 " << r->server_p50_ms << " ms";
}

// A server that accepts and then says nothing is an error within the reply
// timeout, not a hung test.
TEST(ServerLoad, ASilentServerIsAnErrorNotAHang) {
  asio::io_context ioc;
  tcp::acceptor acceptor(ioc, tcp::endpoint(asio::ip::make_address("127.0.0.1"), 0));
  tcp::socket held(ioc);
  std::thread accept([&] { acceptor.accept(held); });
  ServerLoadOptions lo;
  lo.port = acceptor.local_endpoint().port();
  lo.clients = 1;
  lo.seconds = 30;
  lo.reply_timeout_s = 0.5;
  const auto t0 = std::chrono::steady_clock::now();
  Result<ServerLoadResult> r = RunServerLoad(lo);
  const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  accept.join();
  ASSERT_TRUE(r.ok());
  EXPECT_EQ(r->clients, 0);
  EXPECT_EQ(r->errors, 1);
  ASSERT_FALSE(r->first_errors.empty());
  EXPECT_NE(r->first_errors[0].find("handshake"), std::string::npos) << r->first_errors[0];
  EXPECT_LT(s, 5);
}

}  // namespace
