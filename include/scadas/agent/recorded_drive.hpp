// RecordedDriveVehicle: the virtual car with a recorded drive playing on it.
//
// A replay whose lines give a "recording" (core/replay.hpp) runs over this
// vehicle: before each turn it plays the recording up to the turn's time,
// keeping the last frames as the SUMO vehicle keeps the bridge's
// (RecentFrames), and applies the telemetry track's records up to then to
// the car, so the agent fuses the frames that arrived since the last turn
// at the recording's own pace, exactly as it does with the simulator.
// Without a recording playing it is the virtual car, unchanged.
//
// The recording's clock starts at the car's time when it starts (0 for a
// replay that begins with it): frame and telemetry times are that plus the
// recording's own. Not thread-safe: the scripted session's one agent uses it.
#pragma once

#include <deque>
#include <memory>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "scadas/core/status.hpp"
#include "scadas/core/vehicle.hpp"
#include "scadas/sim/virtual_vehicle.hpp"
#include "scadas/vision/drive_recording.hpp"

namespace scadas {

class RecordedDriveVehicle final : public Vehicle {
 public:
  // `car` is borrowed and must outlive this.
  explicit RecordedDriveVehicle(VirtualVehicle* car) : car_(car) {}

  // Starts playing `recording` (the frames kept so far are dropped), with
  // `track`'s telemetry records (ReadTelemetryTrack) applied as their time comes.
  void Play(std::unique_ptr<DriveRecording> recording, std::vector<nlohmann::json> track);
  // Back to the bare virtual car (its last frames are dropped).
  void Stop();
  bool playing() const { return recording_ != nullptr; }

  // Plays up to `at_s` seconds into the recording: frames up to then join the
  // kept ones, track records up to then are applied, and the car's clock is
  // set to that time. Returns how many frames arrived. A frame that cannot
  // be read, or a track record the car refuses, is an error naming it.
  Result<int> PlayUntil(double at_s);
  // The recording's last frame time seen so far (its end once played out).
  double last_frame_s() const { return last_frame_s_; }
  bool ended() const { return ended_; }

  Result<Telemetry> ReadTelemetry() override { return car_->ReadTelemetry(); }
  CommandResult Apply(const FunctionCall& call) override { return car_->Apply(call); }
  std::optional<std::string> LatestFrameJpeg() override;
  std::vector<CameraFrame> RecentFrames() override;
  void AdvanceBetweenTurns() override { car_->AdvanceBetweenTurns(); }

  // As many frames as the SUMO vehicle keeps (a few seconds at 2 Hz).
  static constexpr size_t kKeptFrames = 12;

 private:
  Status ApplyTrackUntil(double at_s);

  VirtualVehicle* car_;
  std::unique_ptr<DriveRecording> recording_;
  std::vector<nlohmann::json> track_;
  size_t next_track_ = 0;
  std::optional<RecordedFrame> ahead_;  // read, not yet due
  std::deque<CameraFrame> kept_;
  double offset_s_ = 0;  // the car's time when the recording started
  double last_frame_s_ = 0;
  bool ended_ = false;
};

}  // namespace scadas
