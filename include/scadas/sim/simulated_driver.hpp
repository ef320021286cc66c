// SimulatedDriver: the car's own signals (wipers, headlights, fog lights,
// outside temperature) as a driver would set them in the scenario's weather.
//
// The SUMO bridge and the virtual vehicle both ask it, at every step, what
// the signals are now. A driver is drawn from a seed (the same seed, the same
// driver, the same signals at the same times):
//   - rain starts: a driver with a rain sensor (auto wipers) has them wiping
//     within a second; anyone else switches them on a few seconds later
//     (their own reaction, 3..10 s), and now and then forgets for that
//     shower (so wipers off never proves it is dry);
//   - rain stops: wipers off a moment later (a dry screen squeaks);
//   - fog: some drivers switch the fog lights on, a few seconds in;
//   - headlights: on at night, by day for drivers who always drive with
//     them, and for fog-light users in fog;
//   - outside temperature: a plausible value for the weather and the light.
// Plain value in, plain value out: no simulator, no clock of its own.
#pragma once

#include <cstdint>
#include <optional>

#include "scadas/core/scene.hpp"

namespace scadas {

struct DriverHabits {
  bool auto_wipers = false;       // the car's rain sensor runs the wipers
  double wipers_delay_s = 5;      // manual: seconds from the first drops to switching on
  double wipers_off_delay_s = 3;  // seconds from the last drops to switching off
  double forget_chance = 0.15;    // manual: chance of not switching on for a whole shower
  bool uses_fog_lights = false;   // switches them on in fog
  double fog_lights_delay_s = 6;
  bool headlights_by_day = false;  // always drives with dipped beams on

  // The habits of driver `seed`: auto wipers 1 in 3, a reaction of 3..10 s,
  // fog lights 1 in 2, headlights by day 1 in 3.
  static DriverHabits FromSeed(std::uint32_t seed);
};

class SimulatedDriver {
 public:
  explicit SimulatedDriver(std::uint32_t seed)
      : SimulatedDriver(DriverHabits::FromSeed(seed), seed) {}
  SimulatedDriver(DriverHabits habits, std::uint32_t seed);

  // The signals at `time_s` (seconds, not decreasing between calls) in
  // weather `w`; `visibility_m` (when known) tells heavy rain from light.
  CarSignals Update(double time_s, Weather w, std::optional<double> visibility_m, bool night);

  const DriverHabits& habits() const { return habits_; }

 private:
  DriverHabits habits_;
  std::uint32_t seed_;
  Weather weather_ = Weather::kUnknown;
  double since_s_ = 0;   // when the current weather began
  int showers_ = 0;      // rain spells so far (each draws its own "forgot")
  bool forgot_ = false;  // this shower
  bool wiping_ = false;
  double stop_at_ = -1;  // the rain stopped at, while the wipers still run
  Wipers speed_ = Wipers::kOff;
};

// The wiper speed for rain of this visibility (heavier rain, less
// visibility): under 200 m high, under 500 m low, else intermittent.
Wipers WipersForRain(std::optional<double> visibility_m);

// A plausible outside temperature (deg C) for the weather and the light.
double OutsideTemperatureC(Weather w, bool night);

}  // namespace scadas
