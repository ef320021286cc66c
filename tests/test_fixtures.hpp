// What many test files need: a scratch folder, the downtown telemetry and
// the rainy scene the examples use, whole-file reads and writes. Header-only,
// included as "test_fixtures.hpp" from tests/*.cpp.
#pragma once

#include <stdlib.h>

#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include "scadas/core/scene.hpp"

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
