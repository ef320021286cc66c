// A recorded drive played on the virtual car (see recorded_drive.hpp).
#include "scadas/agent/recorded_drive.hpp"

namespace scadas {

void RecordedDriveVehicle::Play(std::unique_ptr<DriveRecording> recording,
                                std::vector<nlohmann::json> track) {
  recording_ = std::move(recording);
  track_ = std::move(track);
  next_track_ = 0;
  ahead_.reset();
  kept_.clear();
  last_frame_s_ = 0;
  ended_ = false;
  Result<Telemetry> t = car_->ReadTelemetry();
  offset_s_ = t.ok() ? t->time_s : 0;
}

void RecordedDriveVehicle::Stop() {
  recording_.reset();
  track_.clear();
  ahead_.reset();
  kept_.clear();
}

Status RecordedDriveVehicle::ApplyTrackUntil(double at_s) {
  for (; next_track_ < track_.size(); ++next_track_) {
    nlohmann::json fields = track_[next_track_];
    if (fields["time_s"].get<double>() > at_s) break;
    fields.erase("time_s");  // the car's clock is the recording's, offset
    if (Status s = car_->Override(fields); !s.ok()) {
      return Status::InvalidArgument("telemetry track record at " +
                                     nlohmann::json(track_[next_track_]["time_s"]).dump() +
                                     " s: " + s.message());
    }
  }
  return Status::Ok();
}

Result<int> RecordedDriveVehicle::PlayUntil(double at_s) {
  if (!recording_) return Status::FailedPrecondition("no recording is playing");
  int arrived = 0;
  while (!ended_) {
    if (!ahead_) {
      Result<std::optional<RecordedFrame>> f = recording_->Next();
      if (!f.ok()) return f.status();
      if (!*f) {
        ended_ = true;
        break;
      }
      ahead_ = std::move(**f);
    }
    if (ahead_->time_s > at_s) break;
    // The car's state when the frame was taken: its road is the frame's.
    if (Status s = ApplyTrackUntil(ahead_->time_s); !s.ok()) return s;
    Result<Telemetry> t = car_->ReadTelemetry();
    kept_.push_back({offset_s_ + ahead_->time_s, t.ok() ? t->edge : "", std::move(ahead_->jpeg)});
    if (kept_.size() > kKeptFrames) kept_.pop_front();
    last_frame_s_ = ahead_->time_s;
    ahead_.reset();
    ++arrived;
  }
  if (Status s = ApplyTrackUntil(at_s); !s.ok()) return s;
  if (Status s = car_->Override({{"time_s", offset_s_ + at_s}}); !s.ok()) return s;
  return arrived;
}

std::optional<std::string> RecordedDriveVehicle::LatestFrameJpeg() {
  if (kept_.empty()) return std::nullopt;
  return kept_.back().jpeg;
}

std::vector<CameraFrame> RecordedDriveVehicle::RecentFrames() {
  return {kept_.begin(), kept_.end()};
}

}  // namespace scadas
