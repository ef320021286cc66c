#include "scadas/core/replay.hpp"

#include <cerrno>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <functional>
#include <sstream>

#include "scadas/core/file_bytes.hpp"

namespace scadas {
namespace {

// "recording": "PATH" or {"path", "telemetry"?, "fps"?, "sample_hz"?}.
Result<ReplayRecording> ParseRecording(
    const nlohmann::json& j, const std::function<std::string(const std::string&)>& resolve) {
  ReplayRecording r;
  if (j.is_string()) {
    r.path = resolve(j.get<std::string>());
    return r;
  }
  if (!j.is_object()) return Status::InvalidArgument("must be a path or an object with \"path\"");
  if (!j.contains("path") || !j["path"].is_string()) {
    return Status::InvalidArgument("missing string field 'path'");
  }
  r.path = resolve(j["path"].get<std::string>());
  for (const auto& [key, v] : j.items()) {
    if (key == "path") continue;
    if (key == "telemetry") {
      if (!v.is_string()) return Status::InvalidArgument("'telemetry' must be a file path");
      r.telemetry_path = resolve(v.get<std::string>());
    } else if (key == "fps" || key == "sample_hz") {
      if (!v.is_number() || !(v.get<double>() > 0) || v.get<double>() > 1000) {
        return Status::InvalidArgument("'" + key + "' must be frames a second, above 0");
      }
      (key == "fps" ? r.fps : r.sample_hz) = v.get<double>();
    } else {
      return Status::InvalidArgument("unknown field '" + key + "'");
    }
  }
  return r;
}

}  // namespace

Result<std::vector<nlohmann::json>> ReadTelemetryTrack(const std::string& path) {
  Result<std::string> text = ReadFileBytes(path);
  if (!text.ok()) return text.status();
  std::vector<nlohmann::json> out;
  std::istringstream in(*text);
  std::string line;
  int n = 0;
  while (std::getline(in, line)) {
    ++n;
    const std::string where = path + ":" + std::to_string(n) + ": ";
    const size_t first = line.find_first_not_of(" \t\r");
    if (first == std::string::npos || line[first] == '#') continue;
    nlohmann::json j = nlohmann::json::parse(line, nullptr, /*allow_exceptions=*/false);
    if (j.is_discarded() || !j.is_object())
      return Status::InvalidArgument(where + "not a JSON object");
    if (!j.contains("time_s") || !j["time_s"].is_number()) {
      return Status::InvalidArgument(where +
                                     "missing number field 'time_s' (seconds into the recording)");
    }
    Telemetry probe;
    if (Status s = TelemetryFromJson(j, &probe); !s.ok()) {
      return Status::InvalidArgument(where + s.message());
    }
    if (!out.empty() && j["time_s"].get<double>() < out.back()["time_s"].get<double>()) {
      return Status::InvalidArgument(where + "time_s goes back in time");
    }
    out.push_back(std::move(j));
  }
  return out;
}

Result<std::vector<ReplayTurn>> ParseReplay(const std::string& text, const std::string& origin,
                                            const std::string& base_dir) {
  std::vector<ReplayTurn> turns;
  std::optional<SceneFacts> scene;
  std::optional<std::string> frame;
  std::optional<ReplayRecording> recording;
  std::optional<double> at_s;  // the previous turn's, in this recording
  std::istringstream in(text);
  std::string line;
  int n = 0;
  auto fail = [&](const std::string& what) {
    return Status::InvalidArgument(origin + ":" + std::to_string(n) + ": " + what);
  };
  // Relative paths are tried from the working directory first (the project
  // root in DESIGN.md's example), then beside the replay file.
  auto resolve = [&base_dir](const std::string& path) {
    std::filesystem::path p(path);
    std::error_code ec;
    if (p.is_relative() && !base_dir.empty() && !std::filesystem::exists(p, ec)) {
      p = std::filesystem::path(base_dir) / p;
    }
    return p.string();
  };
  while (std::getline(in, line)) {
    ++n;
    if (!line.empty() && line.back() == '\r') line.pop_back();
    size_t first = line.find_first_not_of(" \t");
    if (first == std::string::npos || line[first] == '#') continue;
    nlohmann::json j = nlohmann::json::parse(line, nullptr, /*allow_exceptions=*/false);
    if (j.is_discarded()) return fail("not valid JSON");
    if (!j.is_object()) return fail("each line must be a JSON object");
    const bool spoken = j.contains("audio");
    if (spoken && (!j["audio"].is_string() || j.contains("utterance"))) {
      return fail("'audio' must be a WAV file path, given in place of 'utterance'");
    }
    if (!spoken && (!j.contains("utterance") || !j["utterance"].is_string())) {
      return fail("missing string field 'utterance' (or 'audio')");
    }
    ReplayTurn t;
    t.line = n;
    if (spoken) {
      t.audio_path = resolve(j["audio"].get<std::string>());
    } else {
      t.utterance = j["utterance"].get<std::string>();
    }
    if (j.contains("telemetry")) {
      Telemetry probe;
      if (Status s = TelemetryFromJson(j["telemetry"], &probe); !s.ok()) {
        return fail("telemetry: " + s.message());
      }
      t.telemetry = j["telemetry"];
    }
    if (j.contains("scene")) {
      if (j["scene"].is_null()) {
        scene.reset();
      } else {
        SceneFacts f = scene.value_or(SceneFacts{});
        if (Status s = SceneFactsFromJson(j["scene"], &f); !s.ok())
          return fail("scene: " + s.message());
        scene = f;
      }
    }
    if (j.contains("frame")) {
      if (j["frame"].is_null()) {
        frame.reset();
      } else if (!j["frame"].is_string()) {
        return fail("'frame' must be a file path");
      } else {
        frame = resolve(j["frame"].get<std::string>());
        // A scene given on an earlier line no longer describes a new frame.
        if (!j.contains("scene")) scene.reset();
        recording.reset();  // the frame is the whole view now
      }
    }
    if (j.contains("recording")) {
      if (j.contains("frame") && !j["frame"].is_null() && !j["recording"].is_null()) {
        return fail("give 'frame' or 'recording', not both");
      }
      if (j["recording"].is_null()) {
        recording.reset();
      } else {
        Result<ReplayRecording> r = ParseRecording(j["recording"], resolve);
        if (!r.ok()) return fail("recording: " + r.status().message());
        recording = *r;
        recording->line = n;
        at_s.reset();
        frame.reset();
        if (!j.contains("scene")) scene.reset();
      }
    }
    if (j.contains("at_s")) {
      if (!recording) return fail("'at_s' places a turn in a recording; give 'recording' first");
      if (!j["at_s"].is_number() || !std::isfinite(j["at_s"].get<double>()) ||
          j["at_s"].get<double>() < 0) {
        return fail("'at_s' must be seconds into the recording (a number >= 0)");
      }
      const double at = j["at_s"].get<double>();
      if (at_s && at < *at_s) {
        return fail("'at_s' " + j["at_s"].dump() +
                    " goes back in the recording (the turn before was at " +
                    nlohmann::json(*at_s).dump() + ")");
      }
      at_s = at;
    } else if (recording) {
      at_s = at_s.value_or(0) + kTurnSpacingS;
    }
    for (const auto& [key, _] : j.items()) {
      if (key != "utterance" && key != "telemetry" && key != "scene" && key != "frame" &&
          key != "recording" && key != "at_s" && key != "audio") {
        return fail("unknown field '" + key + "'");
      }
    }
    t.scene = scene;
    t.frame_path = frame;
    t.recording = recording;
    if (recording) t.at_s = at_s;
    turns.push_back(std::move(t));
  }
  return turns;
}

Result<std::vector<ReplayTurn>> ReadReplayFile(const std::string& path) {
  Result<std::string> text = ReadFileBytes(path);
  if (!text.ok()) return text.status();
  std::string dir = std::filesystem::path(path).parent_path().string();
  return ParseReplay(*text, path, dir);
}

}  // namespace scadas
