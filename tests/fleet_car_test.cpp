// Issue 18 end to end: cars with the real agent, a real scene memory file
// each and the replicator over its outbox, into a real PostgreSQL. Three
// cars replicate while one is cut off and the server dies, and every car
// keeps talking and actuating; the fleet's usual choice reaches a driver new
// to a place only once k drivers have chosen there.
#include <gtest/gtest.h>

#include <optional>
#include <thread>

#include "fleet_fixture.hpp"
#include "scadas/agent/agent.hpp"
#include "scadas/backends/local/local_modules.hpp"
#include "scadas/memory/memory_outbox.hpp"
#include "scadas/memory/scene_memory.hpp"
#include "scadas/sim/virtual_vehicle.hpp"
#include "tcp_proxy.hpp"
#include "test_fixtures.hpp"

namespace scadas {
namespace {

using std::chrono::milliseconds;

constexpr const char* kAsk = "could you recommend a safe speed for this road";

SceneFacts HighwayFog() {
  SceneFacts f;
  f.road_type = RoadType::kHighway;
  f.weather = Weather::kFog;
  f.visibility_m = 400;
  f.traffic = Traffic::kLight;
  f.light = Light::kDay;
  return f;
}

// One car: its memory file, the virtual vehicle, the agent, and the
// replicator draining the memory's outbox to `url`.
class Car {
 public:
  // Without `fleet`, the car does not replicate (another Car on the same
  // file does).
  Car(const std::string& db, const std::string& vehicle_id, const std::string& driver,
      std::optional<FleetReplicatorOptions> fleet)
      : db_(db) {
    SceneMemoryOptions mo;
    mo.driver = driver;
    mo.vehicle = vehicle_id;
    Result<std::unique_ptr<SceneMemory>> m = SceneMemory::Open(mo, db);
    EXPECT_TRUE(m.ok()) << m.status().ToString();
    if (!m.ok()) return;
    memory_ = std::move(*m);
    Telemetry t = testing::DowntownTelemetry();
    t.speed_limit_mph = 65;
    t.road_type = RoadType::kHighway;
    vehicle_ = std::make_unique<VirtualVehicle>(t);
    AgentOptions o;
    o.memory = memory_.get();
    agent_ = std::make_unique<Agent>(MakeLocalModules(), vehicle_.get(), nullptr, o);
    if (!fleet) return;
    Result<std::unique_ptr<MemoryOutbox>> outbox = MemoryOutbox::Open(db);
    EXPECT_TRUE(outbox.ok()) << outbox.status().ToString();
    if (!outbox.ok()) return;
    auto r = FleetReplicator::Create(std::move(*outbox), std::move(*fleet));
    EXPECT_TRUE(r.ok()) << r.status().ToString();
    if (!r.ok()) return;
    replicator_ = std::move(*r);
    replicator_->Start();
  }

  // Asks for a speed at (edge, pos) and says `answer`; the car must do what
  // was agreed whatever the network is doing. Returns the first reply.
  std::string AskAndAnswer(const std::string& edge, double pos, const std::string& answer) {
    EXPECT_TRUE(vehicle_->Override({{"edge", edge}, {"pos_m", pos}, {"set_speed_mph", 50}}).ok());
    TurnTrace asked = agent_->RunTurn(TurnInput{kAsk, HighwayFog(), std::nullopt});
    EXPECT_TRUE(asked.proposal) << asked.response;
    if (answer.empty()) return asked.response;
    TurnTrace done = agent_->RunTurn(TurnInput{answer, std::nullopt, std::nullopt});
    EXPECT_TRUE(done.command && done.command->ok) << answer << ": " << done.response;
    if (done.command) {
      const double agreed = done.command->call.arguments["speed"].get<double>();
      Result<Telemetry> now = vehicle_->ReadTelemetry();
      EXPECT_TRUE(now.ok() && now->set_speed_mph == agreed) << "the car did not actuate";
    }
    return asked.response;
  }
  long long OutboxRows() {
    Result<std::unique_ptr<MemoryOutbox>> outbox = MemoryOutbox::Open(db_);
    Result<long long> n = outbox.ok() ? (*outbox)->LastSeq() : outbox.status();
    EXPECT_TRUE(n.ok());
    return n.ok() ? *n : -1;
  }
  const FleetReplicator& replicator() const { return *replicator_; }

 private:
  std::string db_;
  std::unique_ptr<SceneMemory> memory_;
  std::unique_ptr<VirtualVehicle> vehicle_;
  std::unique_ptr<Agent> agent_;
  std::unique_ptr<FleetReplicator> replicator_;
};

class FleetCarTest : public FleetDbTest {
 protected:
  void SetUp() override {
    StartFleet();
    if (IsSkipped() || HasFatalFailure()) return;
    AddCarLogin();
  }
  std::unique_ptr<Car> NewCar(const std::string& name, const std::string& driver, int port = 0) {
    return std::make_unique<Car>(dir_.file(name + ".db"), name, driver, CarOptions(port));
  }
  // Another driver at the wheel of car `name`, whose own Car replicates.
  std::unique_ptr<Car> NewDriverOf(const std::string& name, const std::string& driver) {
    return std::make_unique<Car>(dir_.file(name + ".db"), name, driver, std::nullopt);
  }
  testing::TempDir dir_;
};

TEST_F(FleetCarTest, ThreeCarsKeepDrivingThroughACutAndAServerCrashAndLoseNothing) {
  auto proxy = testing::TcpProxy::Start(pg_->port());
  ASSERT_TRUE(proxy.ok());
  std::vector<std::unique_ptr<Car>> cars;
  cars.push_back(NewCar("car1", "ann"));
  cars.push_back(NewCar("car2", "ben"));
  cars.push_back(NewCar("car3", "cat", (*proxy)->port()));
  auto drive_a_lap = [&](int lap) {
    for (auto& car : cars) {
      car->AskAndAnswer("e12", 100 + lap * 60, "yes");
      car->AskAndAnswer("e40", 100 + lap * 60, "make it 35 instead");
    }
  };
  drive_a_lap(0);
  for (auto& car : cars) ASSERT_TRUE(WaitAcked(car->replicator(), car->OutboxRows()));

  (*proxy)->Cut();  // car3 loses the network ...
  drive_a_lap(1);
  ASSERT_TRUE(pg_->Kill().ok());  // ... and then the fleet's server dies
  drive_a_lap(2);
  EXPECT_LT(cars[2]->replicator().Progress().acked_seq, cars[2]->OutboxRows()) << "car3 is cut off";
  for (int i = 0; i < 150 && cars[0]->replicator().Progress().connected; ++i)
    std::this_thread::sleep_for(milliseconds(20));
  EXPECT_FALSE(cars[0]->replicator().Progress().connected);
  ASSERT_TRUE(pg_->Start().ok()) << pg_->Log();
  drive_a_lap(3);
  (*proxy)->Restore();

  admin_ = Admin();
  ASSERT_TRUE(admin_);
  for (auto& car : cars) {
    const long long rows = car->OutboxRows();
    ASSERT_GT(rows, 0);
    ASSERT_TRUE(WaitAcked(car->replicator(), rows)) << car->replicator().Progress().last_error;
  }
  for (const char* vehicle : {"car1", "car2", "car3"}) {
    const long long rows = cars[vehicle[3] - '1']->OutboxRows();
    ExpectExactlyOnce(vehicle, rows);
    // Four laps, two places: eight decisions and eight commands a car.
    EXPECT_EQ(
        Count(std::string("SELECT count(*) FROM fleet_decisions WHERE vehicle='") + vehicle + "'"),
        8);
    EXPECT_EQ(Count(std::string("SELECT count(*) FROM fleet_commands WHERE vehicle='") + vehicle +
                    "' AND ok"),
              8);
  }
}

TEST_F(FleetCarTest, ADriverNewToAPlaceHearsTheFleetOnlyOnceKDriversChoseThere) {
  // Four drivers on two cars choose 35 in the fog at e12@130.
  auto car1 = NewCar("car1", "d1");
  auto car2 = NewCar("car2", "d2");
  car1->AskAndAnswer("e12", 130, "make it 35 instead");
  car2->AskAndAnswer("e12", 130, "make it 35 instead");
  for (const char* d : {"d3", "d4"}) {
    auto car = NewCar(std::string("car_") + d, d);
    car->AskAndAnswer("e12", 130, "make it 35 instead");
    ASSERT_TRUE(WaitAcked(car->replicator(), car->OutboxRows()));
  }
  for (Car* car : {car1.get(), car2.get()}) {
    ASSERT_TRUE(WaitAcked(car->replicator(), car->OutboxRows()));
  }
  auto pulled_after_now = [](const Car& car) {
    const int pulls = car.replicator().Progress().summary_pulls;
    for (int i = 0; i < 250 && car.replicator().Progress().summary_pulls < pulls + 2; ++i)
      std::this_thread::sleep_for(milliseconds(20));
    return car.replicator().Progress().summary_pulls >= pulls + 2;
  };
  ASSERT_TRUE(pulled_after_now(*car1));
  {
    auto newcomer = NewDriverOf("car1", "eve");  // car1's file, another driver at the wheel
    const std::string reply = newcomer->AskAndAnswer("e12", 130, "");
    EXPECT_EQ(reply.find("Drivers here"), std::string::npos)
        << "four drivers are below k: " << reply;
  }
  auto fifth = NewCar("car_d5", "d5");
  fifth->AskAndAnswer("e12", 130, "make it 35 instead");
  ASSERT_TRUE(WaitAcked(fifth->replicator(), fifth->OutboxRows()));
  ASSERT_TRUE(pulled_after_now(*car1));
  auto newcomer = NewDriverOf("car1", "fay");
  const std::string reply = newcomer->AskAndAnswer("e12", 130, "");
  EXPECT_NE(reply.find("Drivers here in fog usually choose 35 MPH."), std::string::npos) << reply;
  EXPECT_EQ(reply.find("d5"), std::string::npos) << "no driver is named: " << reply;
}

}  // namespace
}  // namespace scadas
