#include "session_runner.hpp"

#include <cctype>

#include "scadas/agent/session_runner.hpp"
#include "scadas/backends/local/local_modules.hpp"
#include "scadas/vision/local_scene_analyzer.hpp"

namespace scadas::eval {

ReasoningBackend LocalSessionBackend(const SpeedPolicyParams& policy) {
  ReasoningBackend b;
  b.modules = MakeLocalModules(policy);
  b.vision = MakeLocalSceneAnalyzer();
  return b;
}

Result<ReasoningBackend> OpenAiSessionBackend(const OpenAiBackendOptions& options) {
  OpenAiBackendOptions with_fallback = options;
  if (!with_fallback.local_modules) with_fallback.local_modules = MakeLocalModules;
  Result<OpenAiBackend> b = MakeOpenAiBackend(with_fallback);
  if (!b.ok()) return b.status();
  ReasoningBackend s;
  s.modules = std::move(b->modules);
  s.vision = std::move(b->vision);
  return s;
}

std::filesystem::path RecordingDirFor(const std::string& recordings_dir,
                                      const std::string& session_file, bool memory) {
  return std::filesystem::path(recordings_dir) / std::filesystem::path(session_file).stem() /
         (memory ? "memory" : "no-memory");
}

Result<std::unique_ptr<SceneMemory>> FreshSessionMemory(const std::filesystem::path& scratch,
                                                        const std::string& label) {
  SceneMemoryOptions o;
  o.fixed_time = kSessionMemoryTime;
  o.session = label;
  std::string name = label;
  for (char& ch : name) {
    if (!std::isalnum(static_cast<unsigned char>(ch))) ch = '_';
  }
  std::filesystem::path db = scratch / (name + ".db");
  std::error_code ec;
  std::filesystem::remove(db, ec);
  return SceneMemory::Open(o, db.string());
}

Result<std::vector<TurnTrace>> RunSession(const std::string& file,
                                          const std::vector<ReplayTurn>& turns,
                                          ReasoningBackend backend, SceneMemory* memory) {
  ScriptedSessionOptions options;
  options.agent.memory = memory;
  return RunScriptedSession(file, turns, std::move(backend.modules), backend.vision.get(), options);
}

std::vector<std::string> ModelNotes(const TurnTrace& trace) {
  std::vector<std::string> notes;
  for (const std::string& n : trace.notes) {
    for (const char* module : {"refiner: ", "vision: ", "actuator: ", "responder: "}) {
      if (n.rfind(module, 0) == 0) notes.push_back(n);
    }
  }
  return notes;
}

}  // namespace scadas::eval
