#include "scadas/agent/session_runner.hpp"

#include <algorithm>
#include <map>
#include <memory>
#include <sstream>
#include <utility>

#include "scadas/agent/recorded_drive.hpp"
#include "scadas/core/file_bytes.hpp"
#include "scadas/sim/virtual_vehicle.hpp"
#include "scadas/vision/drive_recording.hpp"

namespace scadas {
namespace {

std::string Where(const std::string& file, const ReplayTurn& t) {
  return file + ":" + std::to_string(t.line) + ": ";
}

// The bytes of every frame the turns name, read once each (a frame carries
// over from line to line).
Result<std::map<std::string, std::string>> ReadFrames(const std::string& file,
                                                      const std::vector<ReplayTurn>& turns) {
  std::map<std::string, std::string> frames;
  for (const ReplayTurn& t : turns) {
    if (!t.frame_path || frames.count(*t.frame_path)) continue;
    Result<std::string> bytes = ReadFileBytes(*t.frame_path);
    if (!bytes.ok()) {
      return Status::InvalidArgument(Where(file, t) + "frame: " + bytes.status().message());
    }
    frames.emplace(*t.frame_path, std::move(*bytes));
  }
  return frames;
}

// Every spoken line's audio, read and checked before the first turn runs.
Result<std::map<int, Pcm>> ReadAudio(const std::string& file, const std::vector<ReplayTurn>& turns,
                                     const SpeechRecognizer* recognizer) {
  std::map<int, Pcm> audio;
  for (const ReplayTurn& t : turns) {
    if (!t.audio_path) continue;
    if (recognizer == nullptr) {
      return Status::InvalidArgument(Where(file, t) + "audio: no speech recogniser");
    }
    Result<Pcm> pcm = ReadWav(*t.audio_path);
    if (!pcm.ok()) {
      return Status::InvalidArgument(Where(file, t) + "audio: " + pcm.status().message());
    }
    audio.emplace(t.line, std::move(*pcm));
  }
  return audio;
}

// A recording, opened before the first turn runs, with its telemetry track.
struct OpenedRecording {
  std::unique_ptr<DriveRecording> frames;
  std::vector<nlohmann::json> track;
};

// Every recording the turns name, by the line that starts it.
Result<std::map<int, OpenedRecording>> OpenRecordings(const std::string& file,
                                                      const std::vector<ReplayTurn>& turns) {
  std::map<int, OpenedRecording> out;
  for (const ReplayTurn& t : turns) {
    if (!t.recording || out.count(t.recording->line)) continue;
    const ReplayRecording& r = *t.recording;
    DriveRecordingOptions o;
    o.fps = r.fps;
    o.sample_hz = r.sample_hz;
    Result<std::unique_ptr<DriveRecording>> frames = DriveRecording::Open(r.path, o);
    if (!frames.ok()) {
      return Status::InvalidArgument(Where(file, t) + "recording: " + frames.status().message());
    }
    OpenedRecording opened{std::move(*frames), {}};
    if (r.telemetry_path) {
      Result<std::vector<nlohmann::json>> track = ReadTelemetryTrack(*r.telemetry_path);
      if (!track.ok()) {
        return Status::InvalidArgument(Where(file, t) +
                                       "recording telemetry: " + track.status().message());
      }
      opened.track = std::move(*track);
    }
    out.emplace(r.line, std::move(opened));
  }
  return out;
}

// What the trace says of the recording at this turn.
std::string RecordingNote(const ReplayTurn& t, int arrived, const RecordedDriveVehicle& v,
                          int belief_frames) {
  std::ostringstream o;
  o << "recording " << t.recording->path << " at " << *t.at_s << " s: " << arrived
    << " frame(s) since the last turn";
  if (arrived > belief_frames) o << " (the belief reads the newest " << belief_frames << ")";
  if (v.ended() && *t.at_s > v.last_frame_s()) o << " (it ends at " << v.last_frame_s() << " s)";
  return o.str();
}

}  // namespace

Result<std::vector<TurnTrace>> RunScriptedSession(const std::string& file,
                                                  const std::vector<ReplayTurn>& turns,
                                                  AgentModules modules, SceneAnalyzer* vision,
                                                  const ScriptedSessionOptions& options) {
  Result<std::map<std::string, std::string>> frames = ReadFrames(file, turns);
  if (!frames.ok()) return frames.status();
  Result<std::map<int, OpenedRecording>> recordings = OpenRecordings(file, turns);
  if (!recordings.ok()) return recordings.status();
  Result<std::map<int, Pcm>> audio = ReadAudio(file, turns, options.recognizer);
  if (!audio.ok()) return audio.status();
  VirtualVehicle car(options.start);
  // The car, with a recorded drive playing on it for the lines that give one.
  RecordedDriveVehicle vehicle(&car);
  int playing_line = 0;
  Agent agent(std::move(modules), &vehicle, vision, options.agent);
  std::vector<TurnTrace> traces;
  for (const ReplayTurn& t : turns) {
    std::optional<std::string> note;
    // The line's telemetry is the car's state from here on: the frames that
    // arrive now are taken on its road, and after the track it still wins.
    auto override = [&car, &file, &t]() -> Status {
      if (!t.telemetry) return Status::Ok();
      if (Status s = car.Override(*t.telemetry); !s.ok()) {
        return Status::InvalidArgument(Where(file, t) + s.message());
      }
      return Status::Ok();
    };
    if (Status s = override(); !s.ok()) return s;
    if (t.recording) {
      if (t.recording->line != playing_line) {
        OpenedRecording& r = recordings->at(t.recording->line);
        vehicle.Play(std::move(r.frames), std::move(r.track));
        playing_line = t.recording->line;
      }
      Result<int> arrived = vehicle.PlayUntil(*t.at_s);
      if (!arrived.ok()) {
        return Status::InvalidArgument(Where(file, t) + "recording: " + arrived.status().message());
      }
      note = RecordingNote(t, *arrived, vehicle, std::max(1, options.agent.belief_frames));
    } else if (vehicle.playing()) {
      vehicle.Stop();
      playing_line = 0;
    }
    if (t.recording) {
      if (Status s = override(); !s.ok()) return s;
    }
    TurnInput in{t.utterance, t.scene, std::nullopt};
    if (t.frame_path) in.frame = frames->at(*t.frame_path);
    if (t.audio_path) {
      Result<Transcript> heard = options.recognizer->Recognize(audio->at(t.line));
      if (!heard.ok()) {
        return Status::InvalidArgument(Where(file, t) + "audio: " + heard.status().message());
      }
      in.utterance = heard->text;
      in.heard_confidence = heard->confidence;
    }
    traces.push_back(agent.RunTurn(in));
    if (note) traces.back().notes.push_back(*note);
    if (options.on_turn) options.on_turn(traces.back());
  }
  return traces;
}

}  // namespace scadas
