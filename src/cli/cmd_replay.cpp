// scadas replay FILE: run a scripted session, one TurnTrace per line.
#include <iostream>
#include <memory>

#include "cli_common.hpp"
#include "scadas/agent/agent.hpp"
#include "scadas/core/replay.hpp"
#include "scadas/core/file_bytes.hpp"
#include "scadas/sim/virtual_vehicle.hpp"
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
  // Every frame must be readable before the first turn runs. A frame next to
  // given scene facts still feeds the scene memory's image descriptor.
  for (const ReplayTurn& t : *turns) {
    if (t.frame_path) {
      Result<std::string> bytes = ReadFileBytes(*t.frame_path);
      if (!bytes.ok()) {
        return Fail(o.file + ":" + std::to_string(t.line) + ": frame: " + bytes.status().message());
      }
    }
  }
  Telemetry start;
  if (!o.scenario.empty()) {
    Result<Telemetry> preset = PresetTelemetry(o.scenario);
    if (!preset.ok()) return Fail(preset.status().message());
    start = *preset;
  }
  Result<std::unique_ptr<SceneMemory>> memory = OpenMemoryForAgent(g, "replay " + o.file);
  if (!memory.ok()) return Fail(memory.status().message());
  VirtualVehicle vehicle(start);
  AgentOptions options = g.AgentOptionsWith(memory->get());
  Agent agent(std::move(backend->modules), &vehicle, backend->vision.get(), options);
  for (const ReplayTurn& t : *turns) {
    if (t.telemetry) {
      if (Status s = vehicle.Override(*t.telemetry); !s.ok()) return Fail(s.message());
    }
    TurnInput in{t.utterance, t.scene, std::nullopt};
    if (t.frame_path) {
      Result<std::string> bytes = ReadFileBytes(*t.frame_path);
      if (bytes.ok()) in.frame = std::move(*bytes);
    }
    PrintTurn(agent.RunTurn(in), g.json, std::cout);
  }
  return kExitOk;
}

}  // namespace

void RegisterReplay(CLI::App& app, const GlobalOptions& g, Runner* run) {
  auto opts = std::make_shared<ReplayOptions>();
  CLI::App* sub = app.add_subcommand(
      "replay", "Run a scripted session from a JSONL file (one turn a line) and print each turn");
  sub->add_option("file", opts->file, "Replay file: {\"utterance\", \"telemetry\"?, \"scene\"?, \"frame\"?} per line")
      ->required();
  sub->add_option("--scenario", opts->scenario,
                  "Start the virtual vehicle from a road preset: highway or downtown")
      ->check(CLI::IsMember({"highway", "downtown"}));
  *run = [&g, opts] { return RunReplay(g, *opts); };
}

}  // namespace scadas::cli
