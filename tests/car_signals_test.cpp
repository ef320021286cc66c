// The car's own signals (wipers, lights, outside temperature): optional
// telemetry fields carried through JSON, replay lines and the simulator
// link unchanged, unknown when absent; and the simulated driver who works
// them as a person would in the scenario's weather.
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include "scadas/core/bridge_messages.hpp"
#include "scadas/core/replay.hpp"
#include "scadas/core/scene.hpp"
#include "scadas/sim/simulated_driver.hpp"
#include "scadas/sim/virtual_vehicle.hpp"

namespace scadas {
namespace {

Telemetry WithSignals() {
  Telemetry t;
  t.speed_mph = 40;
  t.edge = "hw_west";
  t.signals.wipers = Wipers::kHigh;
  t.signals.wipers_auto = true;
  t.signals.headlights = true;
  t.signals.fog_lights = false;
  t.signals.outside_temp_c = -2.5;
  return t;
}

TEST(CarSignals, TelemetryJsonRoundTripKeepsEverySignal) {
  const Telemetry t = WithSignals();
  nlohmann::json j = t;
  EXPECT_EQ(j["wipers"], "high");
  EXPECT_EQ(j["wipers_auto"], true);
  EXPECT_EQ(j["fog_lights"], false);
  EXPECT_EQ(j["outside_temp_c"], -2.5);
  Telemetry back;
  ASSERT_TRUE(TelemetryFromJson(j, &back).ok());
  EXPECT_EQ(back, t);
}

TEST(CarSignals, AbsentMeansUnknownNeverOff) {
  Telemetry t;
  nlohmann::json j = t;
  for (const char* key : {"wipers", "wipers_auto", "headlights", "fog_lights", "outside_temp_c"}) {
    EXPECT_FALSE(j.contains(key)) << key << " written though unknown";
  }
  Telemetry back;
  ASSERT_TRUE(TelemetryFromJson(nlohmann::json{{"speed_mph", 30}}, &back).ok());
  EXPECT_FALSE(back.signals.wipers.has_value());
  EXPECT_FALSE(back.signals.Any());
  // Carried over until changed; null makes a signal unknown again.
  Telemetry carried = WithSignals();
  ASSERT_TRUE(
      TelemetryFromJson(nlohmann::json{{"wipers", nullptr}, {"speed_mph", 20}}, &carried).ok());
  EXPECT_FALSE(carried.signals.wipers.has_value());
  EXPECT_EQ(carried.signals.headlights, true);
}

TEST(CarSignals, BadSignalValuesAreErrorsNamingTheField) {
  Telemetry t;
  Status s = TelemetryFromJson(nlohmann::json{{"wipers", "wild"}}, &t);
  EXPECT_EQ(s.code(), Status::Code::kInvalidArgument);
  EXPECT_NE(s.message().find("wipers"), std::string::npos) << s.message();
  EXPECT_FALSE(TelemetryFromJson(nlohmann::json{{"fog_lights", "yes"}}, &t).ok());
  EXPECT_FALSE(TelemetryFromJson(nlohmann::json{{"outside_temp_c", 95}}, &t).ok());
  // Synonyms a user would write.
  ASSERT_TRUE(TelemetryFromJson(nlohmann::json{{"wipers", "auto"}}, &t).ok());
  EXPECT_EQ(t.signals.wipers, Wipers::kIntermittent);
}

TEST(CarSignals, ReplayLinesCarryTheSignalsToTheVirtualCar) {
  Result<std::vector<ReplayTurn>> turns = ParseReplay(
      R"({"utterance": "a", "telemetry": {"wipers": "low", "headlights": true, "outside_temp_c": 4}}
{"utterance": "b", "telemetry": {"wipers": "off"}}
{"utterance": "c", "telemetry": {"wipers": "sideways"}})",
      "drive.jsonl", "");
  ASSERT_FALSE(turns.ok());  // line 3 is bad: nothing runs
  EXPECT_NE(turns.status().message().find("drive.jsonl:3"), std::string::npos);
  turns = ParseReplay(
      R"({"utterance": "a", "telemetry": {"wipers": "low", "headlights": true, "outside_temp_c": 4}}
{"utterance": "b", "telemetry": {"wipers": "off"}})",
      "drive.jsonl", "");
  ASSERT_TRUE(turns.ok()) << turns.status().ToString();
  VirtualVehicle car(Telemetry{});
  ASSERT_TRUE(car.Override(*(*turns)[0].telemetry).ok());
  EXPECT_EQ(car.ReadTelemetry()->signals.wipers, Wipers::kLow);
  EXPECT_EQ(car.ReadTelemetry()->signals.outside_temp_c, 4);
  ASSERT_TRUE(car.Override(*(*turns)[1].telemetry).ok());
  EXPECT_EQ(car.ReadTelemetry()->signals.wipers, Wipers::kOff);
  EXPECT_EQ(car.ReadTelemetry()->signals.headlights, true);  // carried over
}

TEST(CarSignals, BridgeTelemetryMessageRoundTrip) {
  Telemetry t = WithSignals();
  nlohmann::json j = t;
  j["mono_time_s"] = 12.5;
  j["sim_time_s"] = 3.0;
  Result<BridgeMessage> m = DecodeBridgeMessage({"telemetry", j.dump()});
  ASSERT_TRUE(m.ok()) << m.status().ToString();
  Result<Telemetry> back = DecodeTelemetry(m->header);
  ASSERT_TRUE(back.ok()) << back.status().ToString();
  EXPECT_EQ(back->signals, t.signals);
  j["wipers"] = 3;  // a peer sending garbage is refused, not trusted
  EXPECT_EQ(DecodeTelemetry(j).status().code(), Status::Code::kInvalidArgument);
}

DriverHabits Manual(double delay_s) {
  DriverHabits h;
  h.auto_wipers = false;
  h.wipers_delay_s = delay_s;
  h.wipers_off_delay_s = 3;
  h.forget_chance = 0;
  h.uses_fog_lights = true;
  h.fog_lights_delay_s = 5;
  h.headlights_by_day = false;
  return h;
}

TEST(SimulatedDriver, WipersComeOnSecondsAfterTheRainAndGoOffAfterIt) {
  SimulatedDriver d(Manual(6), 1);
  EXPECT_EQ(d.Update(0, Weather::kClear, std::nullopt, false).wipers, Wipers::kOff);
  EXPECT_EQ(d.Update(10, Weather::kRain, 300, false).wipers, Wipers::kOff);  // the first drops
  EXPECT_EQ(d.Update(15, Weather::kRain, 300, false).wipers, Wipers::kOff);
  EXPECT_EQ(d.Update(16.5, Weather::kRain, 300, false).wipers, Wipers::kLow);  // 6 s in
  EXPECT_EQ(d.Update(20, Weather::kClear, std::nullopt, false).wipers, Wipers::kLow);
  EXPECT_EQ(d.Update(23.5, Weather::kClear, std::nullopt, false).wipers, Wipers::kOff);
}

TEST(SimulatedDriver, ARainSensorWipesAtOnceAndAsHardAsTheRain) {
  DriverHabits h = Manual(8);
  h.auto_wipers = true;
  SimulatedDriver d(h, 1);
  d.Update(0, Weather::kRain, 150, false);
  const CarSignals s = d.Update(1.5, Weather::kRain, 150, false);
  EXPECT_EQ(s.wipers, Wipers::kHigh);
  EXPECT_EQ(s.wipers_auto, true);
}

TEST(SimulatedDriver, SomeDriversForgetSomeShowersTheSameWayEveryRun) {
  DriverHabits h = Manual(3);
  h.forget_chance = 0.5;
  int forgotten = 0;
  for (std::uint32_t seed = 1; seed <= 40; ++seed) {
    SimulatedDriver a(h, seed), b(h, seed);
    a.Update(0, Weather::kRain, 300, false);
    b.Update(0, Weather::kRain, 300, false);
    const CarSignals sa = a.Update(20, Weather::kRain, 300, false);
    EXPECT_EQ(sa, b.Update(20, Weather::kRain, 300, false)) << "seed " << seed;
    forgotten += sa.wipers == Wipers::kOff;
  }
  EXPECT_GT(forgotten, 5);   // some forget: wipers off proves nothing
  EXPECT_LT(forgotten, 35);  // most do not
}

TEST(SimulatedDriver, FogLightsInFogHeadlightsAtNightAndAPlausibleTemperature) {
  SimulatedDriver d(Manual(3), 1);
  d.Update(0, Weather::kFog, 80, false);
  EXPECT_EQ(d.Update(2, Weather::kFog, 80, false).fog_lights, false);
  const CarSignals fog = d.Update(6, Weather::kFog, 80, false);
  EXPECT_EQ(fog.fog_lights, true);
  EXPECT_EQ(fog.wipers, Wipers::kOff);
  const CarSignals night = d.Update(7, Weather::kClear, std::nullopt, true);
  EXPECT_EQ(night.headlights, true);
  EXPECT_EQ(night.fog_lights, false);
  ASSERT_TRUE(night.outside_temp_c);
  EXPECT_GT(*night.outside_temp_c, -30);
  EXPECT_LT(*night.outside_temp_c, 40);
  EXPECT_EQ(d.Update(8, Weather::kClear, std::nullopt, false).headlights, false);
}

TEST(VirtualVehicle, DrivesInItsWeatherWithASimulatedDriverUntilToldOtherwise) {
  VirtualVehicleOptions o;
  o.weather = Weather::kRain;
  o.visibility_m = 300;
  o.seconds_per_turn = 5;
  Telemetry start;
  int wiping_after_two_turns = 0;
  for (std::uint32_t seed = 1; seed <= 20; ++seed) {
    o.driver_seed = seed;
    VirtualVehicle car(start, o);
    car.AdvanceBetweenTurns();
    car.AdvanceBetweenTurns();  // 10 s of rain
    const Telemetry t = *car.ReadTelemetry();
    ASSERT_TRUE(t.signals.wipers.has_value());
    wiping_after_two_turns += *t.signals.wipers != Wipers::kOff;
  }
  EXPECT_GE(wiping_after_two_turns, 12);  // most drivers have them on after 10 s
  VirtualVehicle car(start, o);
  ASSERT_TRUE(car.SetSignals({{"wipers", "high"}}).ok());
  car.AdvanceBetweenTurns();
  EXPECT_EQ(car.ReadTelemetry()->signals.wipers, Wipers::kHigh);  // the person's setting stays
  EXPECT_FALSE(car.SetSignals({{"wipers", 7}}).ok());
  // Without a weather the car reports no signals at all: unknown, not off.
  VirtualVehicle plain(start);
  EXPECT_FALSE(plain.ReadTelemetry()->signals.Any());
}

}  // namespace
}  // namespace scadas
