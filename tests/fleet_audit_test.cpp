// The operator's audit and stats over a replicated fleet: choices shown only
// from k drivers, and the agent's recommendations compared across vehicles.
#include "scadas/fleet/fleet_audit.hpp"

#include <gtest/gtest.h>

#include <thread>

#include "fleet_fixture.hpp"
#include "scadas/fleet/fleet_replicator.hpp"
#include "scadas/fleet/in_memory_source.hpp"

namespace scadas {
namespace {

class FleetAuditTest : public FleetDbTest {
 protected:
  void SetUp() override {
    StartFleet();
    if (IsSkipped() || HasFatalFailure()) return;
    CreateLogin("ops", "ops-pw", "scadas_fleet_operator");
    url_ = pg_->TcpUrl("ops", "ops-pw");
  }
  FleetAuditQuery Fog() {
    FleetAuditQuery q;
    q.edge = "e1";
    q.pos_m = 130;  // bucket 2
    q.weather = Weather::kFog;
    return q;
  }
  std::string url_;
};

TEST_F(FleetAuditTest, ChoicesShownFromKDriversWithTheirDistribution) {
  auto a = std::make_unique<InMemorySource>("carA");
  for (const char* d : {"d1", "d2", "d3"}) a->AppendTurn(d, "e1", 30);
  a->AppendTurn("d4", "e1", 25);
  ReplicateAll(std::move(a));
  auto four = AuditFleetPlace(url_, Fog());
  ASSERT_TRUE(four.ok()) << four.status().ToString();
  ASSERT_EQ(four->size(), 1u);
  EXPECT_EQ((*four)[0].drivers, 4);
  EXPECT_FALSE((*four)[0].shown);
  EXPECT_TRUE((*four)[0].histogram.empty());

  auto b = std::make_unique<InMemorySource>("carB");
  b->AppendTurn("d5", "e1", 40, /*recommended_mph=*/35);
  ReplicateAll(std::move(b));
  auto five = AuditFleetPlace(url_, Fog());
  ASSERT_TRUE(five.ok()) << five.status().ToString();
  ASSERT_EQ(five->size(), 1u);
  const FleetPlaceAudit& p = (*five)[0];
  EXPECT_TRUE(p.shown);
  EXPECT_EQ(p.drivers, 5);
  EXPECT_EQ(p.weather, "fog");
  EXPECT_DOUBLE_EQ(p.median_mph, 30);
  EXPECT_DOUBLE_EQ(p.p25_mph, 30);
  EXPECT_DOUBLE_EQ(p.p75_mph, 30);
  std::vector<std::pair<int, int>> bins = {{25, 1}, {30, 3}, {40, 1}};
  EXPECT_EQ(p.histogram, bins);
  EXPECT_EQ(p.recommending_vehicles, 2);
  EXPECT_DOUBLE_EQ(p.recommended_min_mph, 30);
  EXPECT_DOUBLE_EQ(p.recommended_max_mph, 35);

  FleetAuditQuery rain = Fog();
  rain.weather = Weather::kRain;
  EXPECT_TRUE(AuditFleetPlace(url_, rain)->empty());
}

TEST_F(FleetAuditTest, StatsCountRowsAndInconsistentRecommendations) {
  auto a = std::make_unique<InMemorySource>("carA");
  a->AppendTurn("alice", "e1", 30);
  a->AppendTurn("default", "e2", 30);
  auto b = std::make_unique<InMemorySource>("carB");
  b->AppendTurn("bob", "e1", 35, 35);  // carB's agent said 35 where carA's said 30
  b->AppendTurn("default", "e2", 30);
  ReplicateAll(std::move(a));
  ReplicateAll(std::move(b));
  auto st = ReadFleetStats(url_);
  ASSERT_TRUE(st.ok()) << st.status().ToString();
  EXPECT_EQ(st->schema_version, kFleetSchemaVersion);
  EXPECT_EQ(st->scenes, 4);
  EXPECT_EQ(st->recommendations, 4);
  EXPECT_EQ(st->decisions, 4);
  EXPECT_EQ(st->vehicles, 2);
  EXPECT_EQ(st->drivers, 4);  // alice, bob, and each car's default
  EXPECT_EQ(st->places, 2);
  EXPECT_EQ(st->compared_places, 2);
  EXPECT_EQ(st->inconsistent_places, 1);
  ASSERT_EQ(st->worst.size(), 1u);
  EXPECT_EQ(st->worst[0].edge, "e1");
  EXPECT_DOUBLE_EQ(st->worst[0].max_mph - st->worst[0].min_mph, 5);
}

TEST_F(FleetAuditTest, DriverRoleCannotAudit) {
  CreateLogin("alice", "alice-pw", "scadas_fleet_driver");
  auto r = AuditFleetPlace(pg_->TcpUrl("alice", "alice-pw"), Fog());
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.status().message().find("permission denied"), std::string::npos);
  EXPECT_EQ(r.status().message().find("alice-pw"), std::string::npos);
}

}  // namespace
}  // namespace scadas
