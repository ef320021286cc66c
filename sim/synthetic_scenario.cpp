// The synthetic scenario frames: a lap of the highway or downtown map as
// camera views and telemetry, without a simulator.
#include <cmath>
#include <cstdint>
#include <random>
#include <string>

#include "scadas/core/road_conditions.hpp"
#include "scadas/sim/camera_renderer.hpp"

namespace scadas {

Result<SyntheticFrame> SyntheticScenarioFrame(const std::string& scenario, Weather weather,
                                              bool night, int index) {
  if (index < 0) return Status::InvalidArgument("frame index must be >= 0");
  const bool highway = scenario == "highway";
  if (!highway && scenario != "downtown") {
    return Status::InvalidArgument("unknown scenario '" + scenario +
                                   "' (expected highway or downtown)");
  }
  constexpr int kFramesPerLap = 24;
  const int place = index % kFramesPerLap;
  // Traffic and weather vary with the visit, places with the position on the lap.
  std::mt19937 rng(static_cast<std::uint32_t>(index * 7919 + (highway ? 1 : 2)));
  std::uniform_real_distribution<double> u(0, 1);
  SyntheticFrame f;
  CameraView& v = f.view;
  Telemetry& t = f.ego;
  v.seed = static_cast<std::uint32_t>(index + 1);
  if (highway) {
    static const char* kEdges[] = {"hw_south", "hw_east", "hw_north", "hw_west"};
    t.edge = kEdges[place / 6];
    t.pos_m = (place % 6) * 100.0 + 50;
    t.road_type = RoadType::kHighway;
    t.speed_limit_mph = 65;
    v.road_type = RoadType::kHighway;
    v.lanes = 3;
  } else {
    static const char* kEdges[] = {"main_st_w",  "main_st_e",  "first_ave",
                                   "south_st_e", "south_st_w", "west_ave"};
    t.edge = kEdges[place / 4];
    t.pos_m = (place % 4) * 45.0 + 20;
    t.road_type = RoadType::kUrban;
    t.speed_limit_mph = t.edge.rfind("main_st", 0) == 0 ? 35 : 25;
    v.road_type = RoadType::kUrban;
    v.lanes = t.edge.rfind("main_st", 0) == 0 ? 2 : 1;
    v.buildings = true;
  }
  v.ego_lane = static_cast<int>(rng() % static_cast<unsigned>(v.lanes));
  t.lane = v.ego_lane;
  const int n = static_cast<int>(rng() % 8);  // 0..7 vehicles ahead
  for (int i = 0; i < n; ++i) {
    CameraVehicle c;
    c.distance_m = 8 + 140 * u(rng);
    int lane = static_cast<int>(rng() % static_cast<unsigned>(v.lanes));
    c.lateral_m = (lane - v.ego_lane) * (highway ? 3.6 : 3.2) + (u(rng) - 0.5) * 0.6;
    c.truck = highway && lane == 0 && u(rng) < 0.4;
    v.vehicles.push_back(c);
  }
  Weather w = weather;
  bool dark = night;
  double vis = 0;
  if (w == Weather::kUnknown) {
    static const Weather kCycle[] = {Weather::kClear, Weather::kRain, Weather::kFog,
                                     Weather::kClear};
    w = kCycle[index % 4];
    dark = dark || index % 4 == 3;
  }
  // A weather that veils the view (fog) varies in how far it lets one see.
  if (const WeatherRow* row = FindWeather(w); row && row->veils_view) {
    vis = row->visibility_lo_m + (row->visibility_hi_m - row->visibility_lo_m) * u(rng);
  }
  v.weather = w;
  v.night = dark;
  v.fog_beta = vis > 0 ? 3.912 / vis : DefaultFogBeta(w);
  const double limit = *t.speed_limit_mph;
  t.speed_mph = std::round(limit * (w == Weather::kClear ? 0.95 : 0.7));
  t.set_speed_mph = t.speed_mph;
  t.time_s = index * 2.0;
  return f;
}

}  // namespace scadas
