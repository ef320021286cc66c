// Recording the session set for the openai backend: every session run with
// and without a scene memory, every model call saved, so that
// `scadas eval consistency --backend openai` re-runs them offline.
#include <filesystem>

#include "eval_context.hpp"
#include "fake_model.hpp"
#include "scadas/eval/eval.hpp"
#include "session_runner.hpp"

namespace scadas {
namespace fs = std::filesystem;

namespace {

// Empties a session's recording directory of earlier calls (only *.json,
// nothing else a user may have put there), creating it if needed.
Status ClearRecording(const fs::path& dir) {
  std::error_code ec;
  fs::create_directories(dir, ec);
  if (ec) return Status::IOError("cannot create " + dir.string() + ": " + ec.message());
  for (const auto& e : fs::directory_iterator(dir, ec)) {
    if (e.path().extension() == ".json") fs::remove(e.path(), ec);
  }
  if (ec) return Status::IOError("cannot clear " + dir.string() + ": " + ec.message());
  return Status::Ok();
}

int CountCalls(const fs::path& dir) {
  int n = 0;
  std::error_code ec;
  for (const auto& e : fs::directory_iterator(dir, ec)) n += e.path().extension() == ".json";
  return n;
}

}  // namespace

Result<RecordSummary> RecordSessions(const RecordOptions& o) {
  if (o.out_dir.empty()) return Status::InvalidArgument("no directory to record into");
  std::unique_ptr<eval::FakeModel> fake;
  std::unique_ptr<testing::ChatTestServer> server;
  LlmConfig config = o.config;
  if (o.fake_model) {
    eval::FakeModelOptions fo;
    fo.vision_from_local_analyser = true;
    fo.envelopes_dir = o.envelopes_dir;
    fake = std::make_unique<eval::FakeModel>(fo);
    server = std::make_unique<testing::ChatTestServer>(std::ref(*fake));
    config = eval::FakeBackendOptions(*server, HistoryMode::kBounded, 1).config;
  }
  RecordSummary summary;
  summary.real_envelopes = fake && fake->real_envelopes();
  eval::ScratchDir scratch;
  for (const std::string& file : o.sessions) {
    Result<std::vector<ReplayTurn>> turns = ReadReplayFile(file);
    if (!turns.ok()) return turns.status();
    for (bool memory_on : {true, false}) {
      fs::path dir = eval::RecordingDirFor(o.out_dir, file, memory_on);
      if (Status s = ClearRecording(dir); !s.ok()) return s;
      std::unique_ptr<SceneMemory> memory;
      if (memory_on) {
        Result<std::unique_ptr<SceneMemory>> m =
            eval::FreshSessionMemory(scratch.path, fs::path(file).filename().string());
        if (!m.ok()) return m.status();
        memory = std::move(*m);
      }
      OpenAiBackendOptions bo;
      bo.config = config;
      bo.record_dir = dir.string();
      bo.policy = o.policy;
      Result<ReasoningBackend> backend = eval::OpenAiSessionBackend(bo);
      if (!backend.ok()) return backend.status();
      Result<std::vector<TurnTrace>> traces =
          eval::RunSession(file, *turns, std::move(*backend), memory.get());
      if (!traces.ok()) return traces.status();
      for (const TurnTrace& t : *traces) {
        for (const std::string& n : eval::ModelNotes(t)) {
          summary.fallbacks.push_back(fs::path(file).filename().string() +
                                      (memory_on ? "" : " --no-memory") + " turn " +
                                      std::to_string(t.turn) + ": " + n);
        }
      }
      summary.calls += CountCalls(dir);
      ++summary.runs;
    }
  }
  return summary;
}

}  // namespace scadas
