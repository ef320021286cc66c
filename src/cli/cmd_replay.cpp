// scadas replay FILE: run a scripted session, one TurnTrace per line.
#include <iostream>
#include <memory>

#include "cli_common.hpp"
#include "scadas/agent/session_runner.hpp"
#include "scadas/core/replay.hpp"
#include "scadas/sim/virtual_vehicle.hpp"
#include "scadas/speech/pocketsphinx_recognizer.hpp"
#include "scadas/vision/local_scene_analyzer.hpp"
#include "session_printer.hpp"

namespace scadas::cli {
namespace {

struct ReplayOptions {
  std::string file;
  std::string scenario;
};

int RunReplay(const GlobalOptions& g, const ReplayOptions& o) {
  Result<ReasoningBackend> backend = MakeReasoningBackend(g);
  if (!backend.ok()) return Fail(backend.status().message());
  Result<std::vector<ReplayTurn>> turns = ReadReplayFile(o.file);
  if (!turns.ok()) return Fail(turns.status().message());
  ScriptedSessionOptions session;
  if (!o.scenario.empty()) {
    Result<Telemetry> preset = PresetTelemetry(o.scenario);
    if (!preset.ok()) return Fail(preset.status().message());
    session.start = *preset;
  }
  Result<std::unique_ptr<SceneMemory>> memory = OpenMemoryForAgent(g, "replay " + o.file);
  if (!memory.ok()) return Fail(memory.status().message());
  Result<FleetReplication> fleet = StartFleetReplication(g, memory->get(), g.MemoryPath());
  if (!fleet.ok()) return Fail(fleet.status().message());
  session.agent = g.AgentOptionsWith(memory->get());
  // The recogniser is loaded only for a file with spoken lines.
  std::unique_ptr<SpeechRecognizer> recognizer;
  for (const ReplayTurn& t : *turns) {
    if (!t.audio_path || recognizer) continue;
    Result<std::unique_ptr<SpeechRecognizer>> r = MakePocketSphinxRecognizer();
    if (!r.ok()) return Fail(r.status().message());
    recognizer = std::move(*r);
  }
  session.recognizer = recognizer.get();
  session.on_turn = [&g](const TurnTrace& t) { PrintTurn(t, g.json, std::cout); };
  Result<std::vector<TurnTrace>> traces = RunScriptedSession(
      o.file, *turns, std::move(backend->modules), backend->vision.get(), session);
  if (!traces.ok()) return Fail(traces.status().message());
  return kExitOk;
}

}  // namespace

void RegisterReplay(CLI::App& app, const GlobalOptions& g, Runner* run) {
  auto opts = std::make_shared<ReplayOptions>();
  CLI::App* sub = app.add_subcommand(
      "replay", "Run a scripted session from a JSONL file (one turn a line) and print each turn");
  sub->add_option("file", opts->file,
                  "Replay file: {\"utterance\", \"telemetry\"?, \"scene\"?, \"frame\"?, "
                  "\"recording\"?, \"at_s\"?} per line; \"recording\" (a video or a folder of "
                  "frames, or {\"path\", \"telemetry\"?, \"fps\"?, \"sample_hz\"?}) plays a "
                  "recorded drive, its turns at \"at_s\" seconds into it (docs/architecture.md)")
      ->required();
  sub->add_option("--scenario", opts->scenario,
                  "Start the virtual vehicle from a road preset: highway or downtown")
      ->check(CLI::IsMember({"highway", "downtown"}));
  *run = [&g, opts] { return RunReplay(g, *opts); };
}

}  // namespace scadas::cli
