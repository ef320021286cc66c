// A recorded drive: camera frames with their times, read in time order from
// a video file (OpenCV's VideoCapture, inside this module) or a folder of
// frames. `scadas replay` plays one into the scene belief between turns,
// and `scadas vision describe` / `vision eval` read one frame a line.
//
// A folder holds its frames as images (.jpg/.jpeg/.png/.bmp). Their times
// come from an index `index.csv` in the folder (header `time_s,file`, files
// relative to the folder, optional column `weather` with each frame's truth
// for vision eval), else the images in name order at `fps` frames a second.
// A video's frames are sampled at `sample_hz` (times from the video's own
// clock), each re-encoded as JPEG for the analyser.
//
// No OpenCV type crosses this header. Not thread-safe: one reader per user.
#pragma once

#include <memory>
#include <optional>
#include <string>

#include "scadas/core/scene.hpp"
#include "scadas/core/status.hpp"

namespace scadas {

struct DriveRecordingOptions {
  double fps = 1;        // a folder without index.csv: frames a second
  double sample_hz = 2;  // a video: frames a second kept (the bridge's camera rate)
};

struct RecordedFrame {
  double time_s = 0;             // seconds from the recording's start
  std::string name;              // the frame's file, or "VIDEO@12.50s"
  std::string jpeg;              // encoded image
  std::optional<Weather> truth;  // from index.csv's `weather` column
  std::string truth_label;       // as written there ("" none)
};

// True for the names a video file has (.avi .mp4 .mkv .mov .webm .m4v .mpg
// .mpeg .wmv), whatever their case.
bool LooksLikeVideo(const std::string& path);
// A folder, or a file LooksLikeVideo: something DriveRecording::Open reads.
bool LooksLikeRecording(const std::string& path);

class DriveRecording {
 public:
  // kNotFound for a missing path; kInvalidArgument for a folder with no
  // frames, a bad index.csv, a video OpenCV cannot open, or bad options.
  static Result<std::unique_ptr<DriveRecording>> Open(const std::string& path,
                                                      const DriveRecordingOptions& options = {});
  virtual ~DriveRecording() = default;
  // The next frame (times never go back), nullopt at the end. An unreadable
  // frame of a folder is kIOError naming it.
  virtual Result<std::optional<RecordedFrame>> Next() = 0;
  const std::string& path() const { return path_; }

 protected:
  explicit DriveRecording(std::string path) : path_(std::move(path)) {}

 private:
  std::string path_;
};

}  // namespace scadas
