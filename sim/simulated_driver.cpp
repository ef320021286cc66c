// The simulated driver's signals (see simulated_driver.hpp).
#include "scadas/sim/simulated_driver.hpp"

#include <random>

#include "scadas/core/road_conditions.hpp"

namespace scadas {

DriverHabits DriverHabits::FromSeed(std::uint32_t seed) {
  std::mt19937 rng(seed * 2654435761u + 17);
  std::uniform_real_distribution<double> u(0, 1);
  DriverHabits h;
  h.auto_wipers = u(rng) < 1.0 / 3;
  h.wipers_delay_s = 3 + 7 * u(rng);
  h.wipers_off_delay_s = h.auto_wipers ? 1 : 2 + 2 * u(rng);
  h.uses_fog_lights = u(rng) < 0.5;
  h.fog_lights_delay_s = 4 + 6 * u(rng);
  h.headlights_by_day = u(rng) < 1.0 / 3;
  return h;
}

SimulatedDriver::SimulatedDriver(DriverHabits habits, std::uint32_t seed)
    : habits_(habits), seed_(seed) {}

Wipers WipersForRain(std::optional<double> visibility_m) {
  if (!visibility_m) return Wipers::kLow;
  if (*visibility_m < 200) return Wipers::kHigh;
  if (*visibility_m < 500) return Wipers::kLow;
  return Wipers::kIntermittent;
}

double OutsideTemperatureC(Weather w, bool night) {
  // The weather's own air (the road-conditions table); nights are colder
  // by a few degrees.
  const WeatherRow* row = FindWeather(w);
  const double c = row ? row->outside_temp_c : FindWeather(Weather::kClear)->outside_temp_c;
  return night ? c - 5 : c;
}

CarSignals SimulatedDriver::Update(double t, Weather w, std::optional<double> visibility_m,
                                   bool night) {
  if (w != weather_) {
    const bool was_rain = weather_ == Weather::kRain;
    weather_ = w;
    since_s_ = t;
    if (w == Weather::kRain) {
      // Each shower is its own draw, from the seed and its number: the same
      // run forgets the same showers.
      std::mt19937 rng(seed_ * 7919u + static_cast<std::uint32_t>(++showers_) * 104729u);
      forgot_ = !habits_.auto_wipers &&
                std::uniform_real_distribution<double>(0, 1)(rng) < habits_.forget_chance;
      stop_at_ = -1;
    } else if (was_rain && wiping_) {
      stop_at_ = t;
    }
  }
  const double in = t - since_s_;
  if (w == Weather::kRain) {
    const double delay = habits_.auto_wipers ? 1 : habits_.wipers_delay_s;
    if (!forgot_ && in >= delay) {
      wiping_ = true;
      // A rain sensor wipes as the rain needs; a driver picks a speed once.
      speed_ = WipersForRain(visibility_m);
      if (!habits_.auto_wipers && speed_ == Wipers::kHigh && in < delay + 5) speed_ = Wipers::kLow;
    }
  } else if (wiping_ && stop_at_ >= 0 && t - stop_at_ >= habits_.wipers_off_delay_s) {
    wiping_ = false;
    speed_ = Wipers::kOff;
  }
  CarSignals s;
  s.wipers = wiping_ ? speed_ : Wipers::kOff;
  s.wipers_auto = habits_.auto_wipers;
  const bool fog_lights =
      habits_.uses_fog_lights && w == Weather::kFog && in >= habits_.fog_lights_delay_s;
  s.fog_lights = fog_lights;
  s.headlights = night || habits_.headlights_by_day || fog_lights;
  s.outside_temp_c = OutsideTemperatureC(w, night);
  return s;
}

}  // namespace scadas
