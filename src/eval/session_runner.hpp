// Private to eval/: a recorded session (a replay file) run through a fresh
// agent on a virtual vehicle, with the local backend or the openai backend,
// with or without a fresh scene memory. The revisit section, the consistency
// check and the recorder all run sessions this one way, so a recording is
// replayed by exactly the code path that made it.
#pragma once

#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include "scadas/agent/agent.hpp"
#include "scadas/backends/openai/llm_backend.hpp"
#include "scadas/core/replay.hpp"
#include "scadas/core/speed_policy.hpp"
#include "scadas/memory/scene_memory.hpp"

namespace scadas::eval {

// Rows of a session's scene memory are stamped with this time, not the
// clock: the openai backend shows the model when a past visit was, and a
// recorded request must be the same request on every run.
inline constexpr const char* kSessionMemoryTime = "2026-01-01T08:00:00Z";

// The local backend with `policy`, the local scene analyser.
ReasoningBackend LocalSessionBackend(const SpeedPolicyParams& policy);
// The openai backend as configured (a real endpoint, the fake model, a
// recording to replay, a directory to record into).
Result<ReasoningBackend> OpenAiSessionBackend(const OpenAiBackendOptions& options);

// Where a session's model calls are recorded: DIR/<file stem>/memory or
// DIR/<file stem>/no-memory.
std::filesystem::path RecordingDirFor(const std::string& recordings_dir,
                                      const std::string& session_file, bool memory);

// A fresh scene memory file in `scratch` (named after `label`), stamped with
// kSessionMemoryTime.
Result<std::unique_ptr<SceneMemory>> FreshSessionMemory(const std::filesystem::path& scratch,
                                                        const std::string& label);

// RunScriptedSession (scadas/agent/session_runner.hpp) with `backend`'s
// modules and vision, from an empty telemetry; `memory` may be null. A
// telemetry line the vehicle refuses or a frame that cannot be read is an
// error naming the file and line.
Result<std::vector<TurnTrace>> RunSession(const std::string& file,
                                          const std::vector<ReplayTurn>& turns,
                                          ReasoningBackend backend, SceneMemory* memory);

// Notes a module left on the turn ("responder: the model's answer could not
// be used (the recording has no answer ...)", "vision: ..."): on the openai
// backend they say which model answer was missing or refused, the first
// thing to read when a recorded session stops matching.
std::vector<std::string> ModelNotes(const TurnTrace& trace);

}  // namespace scadas::eval
