// CameraCar: the virtual vehicle with the project's camera renderer, two
// frames a second, for the belief's agent test and its bench (no simulator).
// Header-only, included as "camera_car.hpp" from tests/.
#pragma once

#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "scadas/core/vehicle.hpp"
#include "scadas/sim/camera_renderer.hpp"
#include "scadas/sim/virtual_vehicle.hpp"

namespace scadas::testing {

// The virtual vehicle with a camera: Drive() renders the frames the car sees
// on an edge, two a second, like the bridge's camera.
class CameraCar final : public Vehicle {
 public:
  explicit CameraCar(Telemetry t) : car_(t) {}

  void Drive(const std::string& edge, double pos_m, const CameraView& view, int frames) {
    (void)car_.Override({{"edge", edge}, {"pos_m", pos_m}});
    for (int i = 0; i < frames; ++i) {
      CameraView v = view;
      v.seed = static_cast<std::uint32_t>(++seq_ * 7919);
      Result<RenderedFrame> f = RenderCameraFrame(v);
      if (!f.ok()) continue;  // the renderer fails only on bad views
      clock_s_ += 0.5;
      recent_.push_back({clock_s_, edge, f->jpeg});
      if (recent_.size() > 12) recent_.erase(recent_.begin());
    }
  }

  Result<Telemetry> ReadTelemetry() override { return car_.ReadTelemetry(); }
  CommandResult Apply(const FunctionCall& call) override { return car_.Apply(call); }
  std::optional<std::string> LatestFrameJpeg() override {
    if (recent_.empty()) return std::nullopt;
    return recent_.back().jpeg;
  }
  std::vector<CameraFrame> RecentFrames() override { return recent_; }
  Status SetSignals(const nlohmann::json& fields) override { return car_.SetSignals(fields); }

 private:
  VirtualVehicle car_;
  std::vector<CameraFrame> recent_;
  double clock_s_ = 0;
  int seq_ = 0;
};

// A view of `road` in weather `w` (visibility_m <= 0: the weather's default).
inline CameraView View(RoadType road, Weather w, double visibility_m, bool night = false) {
  CameraView v;
  v.road_type = road;
  v.lanes = road == RoadType::kHighway ? 3 : 2;
  v.buildings = road == RoadType::kUrban;
  v.weather = w;
  v.fog_beta = visibility_m > 0 ? 3.912 / visibility_m : 0;
  v.night = night;
  v.vehicles = {{45, 0, 1.8, 1.5, false}};
  return v;
}

}  // namespace scadas::testing
