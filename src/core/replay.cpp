#include "scadas/core/replay.hpp"
#include "scadas/core/file_bytes.hpp"

#include <cerrno>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>

namespace scadas {
namespace {

// Relative paths are tried from the working directory first (the project
// root in DESIGN.md's example), then beside the replay file.
std::string Resolve(const std::string& path, const std::string& base_dir) {
  std::filesystem::path p(path);
  std::error_code ec;
  if (p.is_relative() && !base_dir.empty() && !std::filesystem::exists(p, ec)) {
    p = std::filesystem::path(base_dir) / p;
  }
  return p.string();
}

}  // namespace

Result<std::vector<ReplayTurn>> ParseReplay(const std::string& text, const std::string& origin,
                                            const std::string& base_dir) {
  std::vector<ReplayTurn> turns;
  std::optional<SceneFacts> scene;
  std::optional<std::string> frame;
  std::istringstream in(text);
  std::string line;
  int n = 0;
  auto fail = [&](const std::string& what) {
    return Status::InvalidArgument(origin + ":" + std::to_string(n) + ": " + what);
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
      t.audio_path = Resolve(j["audio"].get<std::string>(), base_dir);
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
        frame = Resolve(j["frame"].get<std::string>(), base_dir);
        // A scene given on an earlier line no longer describes a new frame.
        if (!j.contains("scene")) scene.reset();
      }
    }
    for (const auto& [key, _] : j.items()) {
      if (key != "utterance" && key != "telemetry" && key != "scene" && key != "frame" &&
          key != "audio") {
        return fail("unknown field '" + key + "'");
      }
    }
    t.scene = scene;
    t.frame_path = frame;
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
