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

}  // namespace

Result<std::vector<TurnTrace>> RunScriptedSession(const std::string& file,
                                                  const std::vector<ReplayTurn>& turns,
                                                  AgentModules modules, SceneAnalyzer* vision,
                                                  const ScriptedSessionOptions& options) {
  Result<std::map<std::string, std::string>> frames = ReadFrames(file, turns);
  if (!frames.ok()) return frames.status();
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
    traces.push_back(agent.RunTurn(in));
    if (options.on_turn) options.on_turn(traces.back());
  }
  return traces;
}

}  // namespace scadas
