// Replay input: one JSON line a turn, fields carrying over until changed.
//
//   {"utterance": "...", "telemetry": {...}?, "scene": {...}?, "frame": "path.jpg"?,
//    "recording": "drive.avi" | {"path", "telemetry"?, "fps"?, "sample_hz"?}?, "at_s": 12.5?}
//
// A recording is a recorded drive (a video or a folder of frames,
// vision/drive_recording.hpp) with an optional telemetry track (JSON lines of
// telemetry, each with its `time_s` in the recording). The turns from its
// line on are placed in it at `at_s` (seconds into the recording; without
// it, kTurnSpacingS after the turn before, the first kTurnSpacingS in), and
// the frames and telemetry up to that time feed the scene belief. A line
// giving `frame` or `recording: null` ends it; a new `recording` starts one.
//
// A spoken turn gives "audio": "turn.wav" (a 16-bit PCM mono WAV, resolved as
// frames are; this line only) in place of the utterance: the recogniser's
// transcript is the utterance.
//
// The whole file is read and checked before any turn runs, so a malformed
// file runs nothing and the error names the file and line.
#pragma once

#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "scadas/core/scene.hpp"
#include "scadas/core/status.hpp"

namespace scadas {

// The virtual car's pace between turns (sim/virtual_vehicle.hpp), and so
// the default spacing of turns in a recording.
inline constexpr double kTurnSpacingS = 5;

struct ReplayRecording {
  int line = 0;      // the line that started it: another line starts another
  std::string path;  // video or folder of frames, resolved
  std::optional<std::string> telemetry_path;  // the telemetry track, resolved
  double fps = 1;                             // a folder without index.csv: frames a second
  double sample_hz = 2;                       // a video: frames a second read
};

struct ReplayTurn {
  int line = 0;  // 1-based line in the file
  std::string utterance;
  std::optional<nlohmann::json> telemetry;   // fields given on this line only
  std::optional<SceneFacts> scene;           // effective scene (carried over)
  std::optional<std::string> frame_path;     // effective frame (carried over), resolved
  std::optional<ReplayRecording> recording;  // effective recording (carried over)
  std::optional<double> at_s;                // the turn's time in it (set with a recording)
  std::optional<std::string> audio_path;     // this line's spoken words, resolved
};

// A telemetry track: one JSON object a line, each a telemetry (the fields of
// a replay line's "telemetry", TelemetryFromJson) with its "time_s", the
// times never going back. Blank lines and '#' lines are skipped. Errors name
// the file and line.
Result<std::vector<nlohmann::json>> ReadTelemetryTrack(const std::string& path);

// Parses replay text; `origin` names the source in errors, `base_dir`
// resolves relative frame paths. Blank lines and lines starting with '#' are
// skipped.
Result<std::vector<ReplayTurn>> ParseReplay(const std::string& text, const std::string& origin,
                                            const std::string& base_dir);

// Reads and parses a replay file. A missing or unreadable file is kNotFound /
// kIOError naming the path.
Result<std::vector<ReplayTurn>> ReadReplayFile(const std::string& path);

}  // namespace scadas
