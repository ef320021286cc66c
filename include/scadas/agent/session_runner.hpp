// A scripted session: the turns of a replay file run one by one through a
// fresh agent over a virtual vehicle (with a recorded drive playing on it for
// the lines that give a "recording": agent/recorded_drive.hpp). `scadas replay` and the evaluation
// (revisits, consistency, recording) both run sessions through this, so a
// recording is replayed by exactly the code path that made it.
#pragma once

#include <functional>
#include <string>
#include <vector>

#include "scadas/agent/agent.hpp"
#include "scadas/core/agent_modules.hpp"
#include "scadas/core/replay.hpp"
#include "scadas/core/scene_analyzer.hpp"
#include "scadas/core/speech_recognizer.hpp"
#include "scadas/core/status.hpp"
#include "scadas/core/turn_trace.hpp"
#include "scadas/core/vehicle.hpp"

namespace scadas {

struct ScriptedSessionOptions {
  Telemetry start;  // the virtual vehicle's state before the first line's telemetry
  AgentOptions agent;
  // Called with each turn's trace as soon as the turn ran (e.g. to print it
  // while the session goes on); may be empty.
  std::function<void(const TurnTrace&)> on_turn;
  // Hears the lines that give "audio" (borrowed; null: such a line is an error).
  SpeechRecognizer* recognizer = nullptr;
};

// Runs `turns` (read from `file`, which names the errors) in order and
// returns their traces. Every frame is read, and every recording and its
// telemetry track opened, before the first turn runs, so a missing one runs
// nothing; the error is "FILE:LINE: frame: ..." or "FILE:LINE: recording: ..." (and every spoken
// line's WAV is read first, "FILE:LINE: audio: ..."). A
// telemetry line the vehicle refuses ends the session with "FILE:LINE: ...".
// `vision` may be null (no camera analysis); it must outlive the call.
Result<std::vector<TurnTrace>> RunScriptedSession(const std::string& file,
                                                  const std::vector<ReplayTurn>& turns,
                                                  AgentModules modules, SceneAnalyzer* vision,
                                                  const ScriptedSessionOptions& options);

}  // namespace scadas
