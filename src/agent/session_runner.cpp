#include "scadas/agent/session_runner.hpp"

#include <map>
#include <utility>

#include "scadas/core/file_bytes.hpp"
#include "scadas/sim/virtual_vehicle.hpp"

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
    if (recognizer == nullptr) return Status::InvalidArgument(Where(file, t) + "audio: no speech recogniser");
    Result<Pcm> pcm = ReadWav(*t.audio_path);
    if (!pcm.ok()) return Status::InvalidArgument(Where(file, t) + "audio: " + pcm.status().message());
    audio.emplace(t.line, std::move(*pcm));
  }
  return audio;
}

}  // namespace

Result<std::vector<TurnTrace>> RunScriptedSession(const std::string& file,
                                                  const std::vector<ReplayTurn>& turns,
                                                  AgentModules modules, SceneAnalyzer* vision,
                                                  const ScriptedSessionOptions& options) {
  Result<std::map<std::string, std::string>> frames = ReadFrames(file, turns);
  if (!frames.ok()) return frames.status();
  Result<std::map<int, Pcm>> audio = ReadAudio(file, turns, options.recognizer);
  if (!audio.ok()) return audio.status();
  VirtualVehicle vehicle(options.start);
  Agent agent(std::move(modules), &vehicle, vision, options.agent);
  std::vector<TurnTrace> traces;
  for (const ReplayTurn& t : turns) {
    if (t.telemetry) {
      if (Status s = vehicle.Override(*t.telemetry); !s.ok()) {
        return Status::InvalidArgument(Where(file, t) + s.message());
      }
    }
    TurnInput in{t.utterance, t.scene, std::nullopt};
    if (t.frame_path) in.frame = frames->at(*t.frame_path);
    if (t.audio_path) {
      Result<Transcript> heard = options.recognizer->Recognize(audio->at(t.line));
      if (!heard.ok()) return Status::InvalidArgument(Where(file, t) + "audio: " + heard.status().message());
      in.utterance = heard->text;
      in.heard_confidence = heard->confidence;
    }
    traces.push_back(agent.RunTurn(in));
    if (options.on_turn) options.on_turn(traces.back());
  }
  return traces;
}

}  // namespace scadas
