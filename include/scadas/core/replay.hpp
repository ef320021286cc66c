// Replay input: one JSON line a turn, fields carrying over until changed.
//
//   {"utterance": "...", "telemetry": {...}?, "scene": {...}?, "frame": "path.jpg"?}
//
// A spoken turn gives "audio": "turn.wav" (16-bit PCM mono WAV, resolved as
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

struct ReplayTurn {
  int line = 0;  // 1-based line in the file
  std::string utterance;
  std::optional<nlohmann::json> telemetry;  // fields given on this line only
  std::optional<SceneFacts> scene;          // effective scene (carried over)
  std::optional<std::string> frame_path;    // effective frame (carried over), resolved
  std::optional<std::string> audio_path;    // this line's spoken words, resolved
};

// Parses replay text; `origin` names the source in errors, `base_dir`
// resolves relative frame paths. Blank lines and lines starting with '#' are
// skipped.
Result<std::vector<ReplayTurn>> ParseReplay(const std::string& text, const std::string& origin,
                                            const std::string& base_dir);

// Reads and parses a replay file. A missing or unreadable file is kNotFound /
// kIOError naming the path.
Result<std::vector<ReplayTurn>> ReadReplayFile(const std::string& path);

}  // namespace scadas
