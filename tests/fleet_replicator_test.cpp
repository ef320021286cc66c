// The replicator against a real PostgreSQL: three cars into one fleet, a car
// cut off and rejoining, the server killed mid-stream, the password kept out
// of errors and logs, and the fleet's knowledge pulled down to the car.
#include "scadas/fleet/fleet_replicator.hpp"

#include <gtest/gtest.h>
#include <spdlog/sinks/ostream_sink.h>
#include <spdlog/spdlog.h>

#include <atomic>
#include <sstream>
#include <thread>

#include "fleet_fixture.hpp"
#include "scadas/fleet/in_memory_source.hpp"
#include "tcp_proxy.hpp"

namespace scadas {
namespace {

using std::chrono::milliseconds;
using testing::TcpProxy;

class FleetReplicatorTest : public FleetDbTest {
 protected:
  void SetUp() override {
    StartFleet();
    if (IsSkipped() || HasFatalFailure()) return;
    AddCarLogin();
  }
};

TEST_F(FleetReplicatorTest, ThreeCarsReplicateEveryRowOnce) {
  std::vector<InMemorySource*> sources;
  std::vector<std::unique_ptr<FleetReplicator>> cars;
  for (int c = 0; c < 3; ++c) {
    auto s = std::make_unique<InMemorySource>("car" + std::to_string(c));
    for (int t = 0; t < 40 + 10 * c; ++t) s->AppendTurn("driver" + std::to_string(t % 4), "e1", 30);
    sources.push_back(s.get());
    cars.push_back(Replicator(std::move(s), CarOptions()));
    ASSERT_TRUE(cars.back());
  }
  for (auto& r : cars) r->Start();
  for (int c = 0; c < 3; ++c) {
    long long n = static_cast<long long>(sources[c]->Rows().size());
    ASSERT_TRUE(WaitAcked(*cars[c], n)) << cars[c]->Progress().last_error;
    ExpectExactlyOnce("car" + std::to_string(c), n);
    EXPECT_EQ(cars[c]->Progress().rows_added, n);
  }
  EXPECT_EQ(Count("SELECT count(*) FROM fleet_decisions"), 40 + 50 + 60);
  // The payload landed in columns.
  EXPECT_EQ(
      Count("SELECT count(*) FROM fleet_decisions WHERE vehicle = 'car0' AND edge = 'e1' "
            "AND pos_bucket = 2 AND weather = 'fog' AND final_mph = 30 AND driver LIKE 'driver%'"),
      40);
  EXPECT_EQ(
      Count("SELECT count(*) FROM fleet_recommendations WHERE (arguments->>'speed')::float = 30"),
      150);
}

TEST_F(FleetReplicatorTest, ResendingAnOutboxDoublesNothing) {
  auto s = std::make_unique<InMemorySource>("car0");
  for (int t = 0; t < 30; ++t) s->AppendTurn("alice", "e1", 30);
  std::vector<OutboxRow> rows = s->Rows();
  auto first = Replicator(std::move(s), CarOptions());
  first->Start();
  ASSERT_TRUE(WaitAcked(*first, 90));
  first->Stop();
  // A car restored from a backup taken before its marks: it sends all again.
  auto again = std::make_unique<InMemorySource>("car0");
  for (const OutboxRow& r : rows) again->Append(r.kind, r.driver, r.payload);
  auto second = Replicator(std::move(again), CarOptions());
  second->Start();
  ASSERT_TRUE(WaitAcked(*second, 90));
  EXPECT_EQ(second->Progress().rows_sent, 90);
  EXPECT_EQ(second->Progress().rows_added, 0);
  ExpectExactlyOnce("car0", 90);
}

TEST_F(FleetReplicatorTest, CarCutOffKeepsWritingAndRejoinsLosingNothing) {
  auto proxy = TcpProxy::Start(pg_->port());
  ASSERT_TRUE(proxy.ok());
  auto s = std::make_unique<InMemorySource>("car2");
  InMemorySource* source = s.get();
  auto car = Replicator(std::move(s), CarOptions((*proxy)->port()));
  car->Start();
  for (int t = 0; t < 10; ++t) source->AppendTurn("alice", "e1", 30);
  ASSERT_TRUE(WaitAcked(*car, 30)) << car->Progress().last_error;
  for (int round = 0; round < 2; ++round) {
    // Round 0 drops the link; round 1 goes silent mid-stream.
    if (round == 0)
      (*proxy)->Cut();
    else
      (*proxy)->Blackhole();
    auto until = std::chrono::steady_clock::now() + milliseconds(2500);
    while (std::chrono::steady_clock::now() < until) {
      source->AppendTurn("alice", "e1", 30);
      car->Notify();
      auto t0 = std::chrono::steady_clock::now();
      ReplicationProgress p = car->Progress();
      EXPECT_LT(std::chrono::steady_clock::now() - t0, milliseconds(50));  // never waits
      std::this_thread::sleep_for(milliseconds(30));
    }
    ReplicationProgress cut = car->Progress();
    EXPECT_FALSE(cut.connected) << "round " << round;
    EXPECT_FALSE(cut.last_error.empty());
    EXPECT_GT(cut.lag_rows, 0);
    (*proxy)->Restore();
    long long n = static_cast<long long>(source->Rows().size());
    ASSERT_TRUE(WaitAcked(*car, n)) << car->Progress().last_error;
    ExpectExactlyOnce("car2", n);
  }
  EXPECT_GE(car->Progress().connects, 3);
}

TEST_F(FleetReplicatorTest, ServerKilledMidReplicationLosesNothing) {
  auto s = std::make_unique<InMemorySource>("car1");
  InMemorySource* source = s.get();
  auto car = Replicator(std::move(s), CarOptions());
  car->Start();
  std::atomic<bool> writing{true};
  std::thread turns([&] {
    while (writing) {
      source->AppendTurn("bob", "e2", 35);
      std::this_thread::sleep_for(milliseconds(5));
    }
  });
  std::this_thread::sleep_for(milliseconds(700));
  EXPECT_GT(car->Progress().acked_seq, 0);
  ASSERT_TRUE(pg_->Kill().ok());
  std::this_thread::sleep_for(milliseconds(800));
  EXPECT_FALSE(car->Progress().connected);
  ASSERT_TRUE(pg_->Start().ok()) << pg_->Log();
  std::this_thread::sleep_for(milliseconds(500));
  writing = false;
  turns.join();
  admin_ = Admin();
  ASSERT_TRUE(admin_);
  long long n = static_cast<long long>(source->Rows().size());
  ASSERT_TRUE(WaitAcked(*car, n)) << car->Progress().last_error;
  ExpectExactlyOnce("car1", n);
}

TEST_F(FleetReplicatorTest, PasswordNeverInErrorsOrLogs) {
  std::ostringstream log;
  auto logger = std::make_shared<spdlog::logger>(
      "capture", std::make_shared<spdlog::sinks::ostream_sink_mt>(log));
  auto previous = spdlog::default_logger();
  spdlog::set_default_logger(logger);
  const std::string wrong = "Wr0ng-Pa55-in-URL";
  FleetReplicatorOptions o = CarOptions();
  o.url = pg_->TcpUrl("car", wrong);
  auto car = Replicator(std::make_unique<InMemorySource>("car3"), o);
  car->Start();
  std::this_thread::sleep_for(milliseconds(600));
  ReplicationProgress p = car->Progress();
  car->Stop();
  logger->flush();
  spdlog::set_default_logger(previous);
  EXPECT_FALSE(p.connected);
  EXPECT_NE(p.last_error.find("password authentication failed"), std::string::npos) << p.last_error;
  EXPECT_NE(p.last_error.find("car:***@"), std::string::npos) << p.last_error;
  EXPECT_EQ(p.last_error.find(wrong), std::string::npos) << p.last_error;
  EXPECT_NE(log.str().find("fleet:"), std::string::npos);
  EXPECT_EQ(log.str().find(wrong), std::string::npos) << log.str();
}

TEST_F(FleetReplicatorTest, FleetKnowledgeOfTheRouteIsPulledDown) {
  // Five drivers at e1, four at e2, spread over two cars.
  auto a = std::make_unique<InMemorySource>("carA");
  auto b = std::make_unique<InMemorySource>("carB");
  for (const char* d : {"d1", "d2", "d3"}) a->AppendTurn(d, "e1", 30);
  for (const char* d : {"d4", "d5"}) b->AppendTurn(d, "e1", 40);
  for (const char* d : {"d1", "d2", "d3", "d4"}) b->AppendTurn(d, "e2", 25);
  auto ra = Replicator(std::move(a), CarOptions());
  auto rb = Replicator(std::move(b), CarOptions());
  ra->Start();
  rb->Start();
  ASSERT_TRUE(WaitAcked(*ra, 9) && WaitAcked(*rb, 18));
  auto s = std::make_unique<InMemorySource>("carC", std::vector<std::string>{"e1", "e2"});
  InMemorySource* source = s.get();
  FleetReplicatorOptions o = CarOptions();
  o.summary_interval = milliseconds(100);
  auto rc = Replicator(std::move(s), o);
  rc->Start();
  auto end = std::chrono::steady_clock::now() + milliseconds(5000);
  while (source->Summaries().empty() && std::chrono::steady_clock::now() < end) {
    std::this_thread::sleep_for(milliseconds(20));
  }
  std::vector<FleetPlaceSummary> got = source->Summaries();
  ASSERT_EQ(got.size(), 1u);  // e2 has four drivers: below k
  EXPECT_EQ(got[0].edge, "e1");
  EXPECT_EQ(got[0].pos_bucket, 2);
  EXPECT_EQ(got[0].weather, Weather::kFog);
  EXPECT_EQ(got[0].light, Light::kDay);
  EXPECT_EQ(got[0].drivers, 5);
  EXPECT_DOUBLE_EQ(got[0].median_mph, 30);
  EXPECT_DOUBLE_EQ(got[0].p75_mph, 40);
  EXPECT_FALSE(got[0].updated.empty());
}

TEST_F(FleetReplicatorTest, StopFlushesWithinItsDeadline) {
  auto s = std::make_unique<InMemorySource>("car4");
  for (int t = 0; t < 200; ++t) s->AppendTurn("alice", "e1", 30);
  FleetReplicatorOptions o = CarOptions();
  o.stop_deadline = milliseconds(5000);
  auto car = Replicator(std::move(s), o);
  car->Start();
  auto t0 = std::chrono::steady_clock::now();
  car->Stop();
  EXPECT_LT(std::chrono::steady_clock::now() - t0, milliseconds(6000));
  EXPECT_EQ(car->Progress().acked_seq, 600);
  ExpectExactlyOnce("car4", 600);
}

TEST_F(FleetReplicatorTest, StopReturnsPromptlyWhenTheFleetIsUnreachable) {
  auto proxy = TcpProxy::Start(pg_->port());
  ASSERT_TRUE(proxy.ok());
  (*proxy)->Blackhole();
  auto s = std::make_unique<InMemorySource>("car5");
  s->AppendTurn("alice", "e1", 30);
  FleetReplicatorOptions o = CarOptions((*proxy)->port());
  o.stop_deadline = milliseconds(300);
  auto car = Replicator(std::move(s), o);
  car->Start();
  std::this_thread::sleep_for(milliseconds(200));
  auto t0 = std::chrono::steady_clock::now();
  car->Stop();
  // At most the connect in flight (connect_timeout) plus the flush budget.
  EXPECT_LT(std::chrono::steady_clock::now() - t0, milliseconds(1800));
  EXPECT_EQ(car->Progress().acked_seq, 0);
}

}  // namespace
}  // namespace scadas
