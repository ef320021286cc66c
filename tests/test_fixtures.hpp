// What many test files need: a scratch folder, the downtown telemetry and
// the rainy scene the examples use, a fleet summary, whole-file reads and
// writes. Header-only, included as "test_fixtures.hpp" from tests/*.cpp.
#pragma once

#include <stdlib.h>

#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include "scadas/core/scene.hpp"
#include "scadas/memory/memory_outbox.hpp"
#include "scadas/memory/scene_memory.hpp"

namespace scadas::testing {

// A fresh folder under the temp dir, removed with everything in it.
class TempDir {
 public:
  explicit TempDir(const std::string& prefix = "scadas-test") {
    std::string tmpl = (std::filesystem::temp_directory_path() / (prefix + "-XXXXXX")).string();
    if (mkdtemp(tmpl.data()) != nullptr) path_ = tmpl;
  }
  ~TempDir() {
    std::error_code ec;
    if (!path_.empty()) std::filesystem::remove_all(path_, ec);
  }
  TempDir(const TempDir&) = delete;
  TempDir& operator=(const TempDir&) = delete;
  const std::string& path() const { return path_; }
  std::string file(const std::string& name) const {
    return (std::filesystem::path(path_) / name).string();
  }

 private:
  std::string path_;
};

// Downtown at 42 mph under a 45 mph limit, on edge e12 (the paper's example).
inline Telemetry DowntownTelemetry() {
  Telemetry t;
  t.speed_mph = 42;
  t.set_speed_mph = 42;
  t.speed_limit_mph = 45;
  t.road_type = RoadType::kUrban;
  t.edge = "e12";
  return t;
}

// Urban rain, 250 m visibility, moderate traffic, daylight.
inline SceneFacts RainScene() {
  SceneFacts s;
  s.road_type = RoadType::kUrban;
  s.weather = Weather::kRain;
  s.visibility_m = 250;
  s.traffic = Traffic::kModerate;
  s.light = Light::kDay;
  return s;
}

// What the fleet knows about the place at `pos_m` on `edge`, as pulled down
// into a car's memory: seven drivers usually choose 30 mph there in fog by
// day (quartiles 30 and 35).
inline FleetPlaceSummary SevenDriversChoose30InFogAt(const std::string& edge, double pos_m) {
  FleetPlaceSummary f;
  f.edge = edge;
  f.pos_bucket = static_cast<long long>(pos_m / kPositionBucketM);
  f.weather = Weather::kFog;
  f.light = Light::kDay;
  f.drivers = 7;
  f.median_mph = 30;
  f.p25_mph = 30;
  f.p75_mph = 35;
  return f;
}

inline std::string ReadAll(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

inline void WriteAll(const std::string& path, const std::string& bytes) {
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  out << bytes;
}

}  // namespace scadas::testing
