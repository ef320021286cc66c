// Shared pieces of the scadas command line (private to src/cli).
#pragma once

#include <CLI/CLI.hpp>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "scadas/agent/agent.hpp"
#include "scadas/backends/openai/llm_client.hpp"
#include "scadas/core/scene_analyzer.hpp"
#include "scadas/core/units.hpp"
#include "scadas/fleet/fleet_replicator.hpp"
#include "scadas/memory/scene_memory.hpp"

namespace scadas::cli {

// Options every subcommand accepts, before or after its name.
struct GlobalOptions {
  bool json = false;
  std::string backend = "local";
  std::string memory_path;  // "" = DefaultMemoryPath()
  bool no_memory = false;
  std::string driver = kDefaultDriver;  // whose rows are written and answered for
  std::string vehicle;                  // "" = the memory database's own vehicle id
  std::string fleet_url;     // --fleet / SCADAS_FLEET_URL: "" = no fleet (never logged as given)
  bool always_look = false;  // never reuse a remembered view instead of vision
  std::string units = "imperial";
  std::string log_level = "warn";
  std::string record_dir;      // openai: save every model call here
  std::string replay_llm_dir;  // openai: answer from a recording
  std::string history = "bounded";
  std::string prompts_dir;
  bool no_stream = false;  // openai: whole replies, no server-sent events
  // openai: "when-unsure" (the default: the guard holds the model to a sure
  // grammar anyway, so asking it costs the first word a second) or "always".
  std::string refiner_model = "when-unsure";
  LlmSettings llm;               // --model, --base-url (or their environment variables)
  double turn_deadline_s = 2.0;  // openai: --turn-deadline
  int context_tokens = 0;        // openai: --context-tokens (0: ask the server)
  Units ParsedUnits() const { return units == "metric" ? Units::kMetric : Units::kImperial; }
  std::string MemoryPath() const { return memory_path.empty() ? DefaultMemoryPath() : memory_path; }
  // The scene memory's options these flags ask for (--driver, --vehicle).
  SceneMemoryOptions MemoryOptions(const std::string& session = "") const {
    SceneMemoryOptions o;
    o.session = session;
    o.driver = driver;
    o.vehicle = vehicle;
    return o;
  }
  // The agent's options these flags ask for, with `memory` (may be null).
  AgentOptions AgentOptionsWith(SceneMemory* memory) const {
    AgentOptions a;
    a.units = ParsedUnits();
    a.memory = memory;
    a.reuse_remembered_views = !always_look;
    return a;
  }
};

// Exit codes: 0 ok, 1 the job ran and found a problem (e.g. a regression), 2 bad input.
constexpr int kExitOk = 0;
constexpr int kExitBadInput = 2;

// Prints "scadas: error: <message>" on stderr and returns kExitBadInput.
int Fail(const std::string& message);
// "a, b, c": a list of choices in an option's help text.
std::string JoinNames(const std::vector<std::string>& names);

// A subcommand's body, run after parsing succeeded.
using Runner = std::function<int()>;

// Each Register* adds one subcommand to `app` and stores its runner in *run.
void RegisterReplay(CLI::App& app, const GlobalOptions& g, Runner* run);
void RegisterChat(CLI::App& app, const GlobalOptions& g, Runner* run);
// `scadas memory audit|stats|rebuild-index|bench`.
void RegisterMemory(CLI::App& app, const GlobalOptions& g,
                    std::vector<std::pair<CLI::App*, Runner>>* runners);

// The scene memory at --memory (or the default path). For the agent
// (replay, chat): null with --no-memory; when the default path cannot be
// opened, a warning and null (an explicit --memory that fails is an error).
// `session` labels the rows this process writes (the agent's gets a start time added).
Result<std::unique_ptr<SceneMemory>> OpenMemory(const GlobalOptions& g, bool* used_default,
                                                const std::string& session = "");
Result<std::unique_ptr<SceneMemory>> OpenMemoryForAgent(const GlobalOptions& g,
                                                        const std::string& session);

// Replicating the car's memory to the fleet while a command runs (--fleet):
// the outbox drained in the background, the fleet's knowledge of the car's
// places pulled down; stopped (flushing for at most its deadline) when this
// goes out of scope, with a line on stderr saying what is still waiting.
class FleetReplication {
 public:
  FleetReplication() = default;  // inactive: no fleet, or no memory
  explicit FleetReplication(std::unique_ptr<FleetReplicator> replicator);
  FleetReplication(FleetReplication&&) noexcept;
  FleetReplication& operator=(FleetReplication&&) noexcept;
  ~FleetReplication();

 private:
  std::unique_ptr<FleetReplicator> replicator_;
};
// Starts it for `memory`, open at `path` (so migrated); inactive without
// --fleet or without a memory. A bad URL or an unreadable password file is
// an error; an unreachable fleet is not (the car works offline and catches
// up later).
Result<FleetReplication> StartFleetReplication(const GlobalOptions& g, const SceneMemory* memory,
                                               const std::string& path);

// `scadas fleet audit|stats|bench|sync` (the fleet database, --fleet URL).
void RegisterFleet(CLI::App& app, const GlobalOptions& g,
                   std::vector<std::pair<CLI::App*, Runner>>* runners);

void RegisterVision(CLI::App& app, const GlobalOptions& g, Runner* run);
// `scadas listen FILE.wav...`: the on-board recogniser's transcripts.
void RegisterListen(CLI::App& app, const GlobalOptions& g, Runner* run);
void RegisterSim(CLI::App& app, const GlobalOptions& g, Runner* run);
void RegisterDemo(CLI::App& app, const GlobalOptions& g, Runner* run);
// `scadas serve` and `scadas serve bench`.
void RegisterServe(CLI::App& app, const GlobalOptions& g,
                   std::vector<std::pair<CLI::App*, Runner>>* runners);
// `scadas eval` and `scadas eval consistency`.
void RegisterEval(CLI::App& app, const GlobalOptions& g, Runner* run);
// `scadas doctor`: probe the model server.
void RegisterDoctor(CLI::App& app, const GlobalOptions& g, Runner* run);
// `scadas test-server`: the scripted model over HTTP, for trying the openai backend.
void RegisterTestServer(CLI::App& app, const GlobalOptions& g, Runner* run);

// Adds --config to `app`: a TOML file of option values, the lowest layer
// (flags, then environment, then the file). Default $SCADAS_CONFIG, else
// $XDG_CONFIG_HOME/scadas/config.toml (~/.config/...) if it exists. Fails
// when SCADAS_CONFIG names no file.
Status UseConfigFile(CLI::App& app);

// The reasoning modules and the scene analyser the --backend flag selects.
Result<ReasoningBackend> MakeReasoningBackend(const GlobalOptions& g);

}  // namespace scadas::cli
