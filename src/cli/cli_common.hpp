// Shared pieces of the scadas command line (private to src/cli).
#pragma once

#include <CLI/CLI.hpp>
#include <functional>
#include <string>

#include "scadas/units.hpp"

namespace scadas::cli {

// Options every subcommand accepts, before or after its name.
struct GlobalOptions {
  bool json = false;
  std::string backend = "local";
  std::string memory_path;
  std::string units = "imperial";
  std::string log_level = "warn";
  Units ParsedUnits() const { return units == "metric" ? Units::kMetric : Units::kImperial; }
};

// Exit codes: 0 ok, 1 the job ran and found a problem (e.g. a regression), 2 bad input.
constexpr int kExitOk = 0;
constexpr int kExitBadInput = 2;

// Prints "scadas: error: <message>" on stderr and returns kExitBadInput.
int Fail(const std::string& message);

// A subcommand's body, run after parsing succeeded.
using Runner = std::function<int()>;

// Each Register* adds one subcommand to `app` and stores its runner in *run.
void RegisterReplay(CLI::App& app, const GlobalOptions& g, Runner* run);
void RegisterChat(CLI::App& app, const GlobalOptions& g, Runner* run);
void RegisterVision(CLI::App& app, const GlobalOptions& g, Runner* run);
void RegisterSim(CLI::App& app, const GlobalOptions& g, Runner* run);
// Subcommands a later issue builds; they say so and exit 2.
void RegisterPlaceholders(CLI::App& app, std::vector<std::pair<CLI::App*, Runner>>* runners);

// Checks the backend choice: the openai backend is not built yet.
int CheckBackend(const GlobalOptions& g);

}  // namespace scadas::cli
