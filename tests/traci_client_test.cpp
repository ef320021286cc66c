// The TraCI client against a real sumo: round trips, a set speed SUMO applies,
// and clear errors when sumo is missing, misconfigured or dies.
#include "traci_client.hpp"

#include <gtest/gtest.h>

#include <unistd.h>

#include <algorithm>
#include <cmath>

#include "traci_constants.hpp"

namespace scadas::sim {
namespace {

constexpr double kMps = 0.44704;  // one mph

SumoLaunch Scenario(const std::string& name) {
  SumoLaunch l;
  l.args = {"-c", std::string(SCADAS_SCENARIO_DIR) + "/" + name + ".sumocfg"};
  return l;
}

TEST(TraciClient, RoundTripsAgainstRealSumo) {
  Result<std::unique_ptr<SumoProcess>> p = SumoProcess::Start(Scenario("highway"));
  ASSERT_TRUE(p.ok()) << p.status().ToString();
  TraciClient& c = (*p)->client();
  Result<TraciClient::Version> v = c.GetVersion();
  ASSERT_TRUE(v.ok()) << v.status().ToString();
  EXPECT_EQ(v->api, libsumo::TRACI_VERSION);
  EXPECT_NE(v->sumo.find("SUMO"), std::string::npos);
  ASSERT_TRUE(c.SimulationStep(60).ok());
  EXPECT_NEAR(*c.GetTime(), 60, 1e-9);
  Result<std::vector<std::string>> ids = c.GetVehicleIds();
  ASSERT_TRUE(ids.ok());
  EXPECT_NE(std::find(ids->begin(), ids->end(), "ego"), ids->end());
  EXPECT_GT(ids->size(), 10u);
  Result<double> speed = c.GetVehicleDouble(traci::kSpeed, "ego");
  ASSERT_TRUE(speed.ok());
  EXPECT_GT(*speed, 10);
  Result<std::string> road = c.GetVehicleString(traci::kRoadId, "ego");
  ASSERT_TRUE(road.ok());
  EXPECT_EQ(road->rfind("hw_", 0), 0u) << *road;
  Result<int> lane = c.GetVehicleInt(traci::kLaneIndex, "ego");
  ASSERT_TRUE(lane.ok());
  EXPECT_GE(*lane, 0);
  EXPECT_LE(*lane, 2);
  EXPECT_TRUE(c.GetVehicleDouble(traci::kLanePosition, "ego").ok());
  EXPECT_TRUE(c.GetVehiclePosition("ego").ok());
  EXPECT_TRUE(c.GetLeader("ego", 200).ok());
  Result<double> limit = c.GetLaneMaxSpeed("hw_south_0");
  ASSERT_TRUE(limit.ok());
  EXPECT_NEAR(*limit / kMps, 65, 0.1);
  EXPECT_EQ(*c.GetVehicleString(traci::kTypeId, "ego"), "ego");
  // An unknown vehicle is SUMO's error, passed on.
  Result<double> none = c.GetVehicleDouble(traci::kSpeed, "nobody");
  EXPECT_EQ(none.status().code(), Status::Code::kInvalidArgument);
  EXPECT_NE(none.status().message().find("nobody"), std::string::npos);
  EXPECT_TRUE(c.Close().ok());
}

TEST(TraciClient, SetMaxSpeedIsAppliedBySumo) {
  Result<std::unique_ptr<SumoProcess>> p = SumoProcess::Start(Scenario("highway"));
  ASSERT_TRUE(p.ok()) << p.status().ToString();
  TraciClient& c = (*p)->client();
  ASSERT_TRUE(c.SimulationStep(45).ok());
  ASSERT_TRUE(c.SetMaxSpeed("ego", 40 * kMps).ok());
  ASSERT_TRUE(c.SetTau("ego", 2.0).ok());
  ASSERT_TRUE(c.SetLaneChangeMode("ego", 1).ok());
  ASSERT_TRUE(c.SetSpeedMode("ego", 31).ok());
  ASSERT_TRUE(c.SimulationStep(90).ok());
  EXPECT_NEAR(*c.GetVehicleDouble(traci::kSpeed, "ego") / kMps, 40, 2);
  EXPECT_NEAR(*c.GetVehicleDouble(traci::kMaxSpeed, "ego") / kMps, 40, 1e-6);
  EXPECT_NEAR(*c.GetVehicleDouble(traci::kTau, "ego"), 2.0, 1e-9);
  // setSpeed pins the speed until released with -1.
  ASSERT_TRUE(c.SetSpeed("ego", 10).ok());
  ASSERT_TRUE(c.SimulationStep(110).ok());
  EXPECT_NEAR(*c.GetVehicleDouble(traci::kSpeed, "ego"), 10, 0.5);
  EXPECT_TRUE(c.SetSpeed("ego", -1).ok());
}

TEST(SumoProcess, MissingBinaryIsNotFoundWithAHint) {
  SumoLaunch l = Scenario("highway");
  l.binary = "sumo-that-does-not-exist";
  Result<std::unique_ptr<SumoProcess>> p = SumoProcess::Start(l);
  ASSERT_FALSE(p.ok());
  EXPECT_EQ(p.status().code(), Status::Code::kNotFound);
  EXPECT_NE(p.status().message().find("install"), std::string::npos);
}

TEST(SumoProcess, BadConfigSaysWhySumoExited) {
  SumoLaunch l;
  l.args = {"-c", "/nonexistent/x.sumocfg"};
  Result<std::unique_ptr<SumoProcess>> p = SumoProcess::Start(l);
  ASSERT_FALSE(p.ok());
  EXPECT_EQ(p.status().code(), Status::Code::kUnavailable);
  EXPECT_NE(p.status().message().find("exited with code"), std::string::npos);
  EXPECT_NE(p.status().message().find("x.sumocfg"), std::string::npos) << p.status().message();
}

TEST(SumoProcess, DeadSumoGivesUnavailableNotAHang) {
  Result<std::unique_ptr<SumoProcess>> p = SumoProcess::Start(Scenario("downtown"));
  ASSERT_TRUE(p.ok()) << p.status().ToString();
  ASSERT_TRUE((*p)->client().SimulationStep(5).ok());
  (*p)->Kill();
  Status s = (*p)->client().SimulationStep(10);
  EXPECT_EQ(s.code(), Status::Code::kUnavailable);
  EXPECT_NE(s.message().find("SUMO is not reachable"), std::string::npos) << s.message();
  // Later calls fail the same way, immediately.
  EXPECT_EQ((*p)->client().GetTime().status().code(), Status::Code::kUnavailable);
  for (int i = 0; i < 100 && (*p)->Alive(); ++i) usleep(10000);
  EXPECT_FALSE((*p)->Alive());
  EXPECT_NE((*p)->exit_description().find("signal 9"), std::string::npos);
}

}  // namespace
}  // namespace scadas::sim
