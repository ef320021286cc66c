// scadas: the command line. Thin: parse, pick the subcommand, run it.
#include <spdlog/sinks/stdout_color_sinks.h>
#include <spdlog/spdlog.h>

#include <iostream>

#include "cli_common.hpp"

namespace scadas::cli {

int Fail(const std::string& message) {
  std::cerr << "scadas: error: " << message << "\n";
  return kExitBadInput;
}

int CheckBackend(const GlobalOptions& g) {
  if (g.backend == "openai") {
    return Fail("the openai backend is not built yet; use --backend local");
  }
  return kExitOk;
}

}  // namespace scadas::cli

int main(int argc, char** argv) {
  using namespace scadas::cli;
  CLI::App app{
      "scadas: scene-aware conversational driver assistance.\n"
      "Talk to the car, get speed recommendations you can explain, and change the ADAS\n"
      "(set speed, following gap, lane keeping) only after you confirm."};
  app.require_subcommand(1);
  app.fallthrough();  // the global flags work after the subcommand name too
  GlobalOptions g;
  app.add_flag("--json", g.json, "Print machine-readable JSON lines instead of text");
  app.add_option("--backend", g.backend, "Reasoning backend")
      ->check(CLI::IsMember({"local", "openai"}))
      ->envname("SCADAS_BACKEND")
      ->capture_default_str();
  app.add_option("--memory", g.memory_path, "Scene memory database file");
  app.add_option("--units", g.units, "Units spoken and shown")
      ->check(CLI::IsMember({"imperial", "metric"}))
      ->capture_default_str();
  app.add_option("--log-level", g.log_level, "Log level on stderr")
      ->check(CLI::IsMember({"trace", "debug", "info", "warn", "error", "off"}))
      ->capture_default_str();

  std::vector<std::pair<CLI::App*, Runner>> runners;
  Runner replay, chat, vision;
  RegisterReplay(app, g, &replay);
  runners.emplace_back(app.get_subcommand("replay"), replay);
  RegisterChat(app, g, &chat);
  runners.emplace_back(app.get_subcommand("chat"), chat);
  RegisterVision(app, g, &vision);
  runners.emplace_back(app.get_subcommand("vision"), vision);
  Runner sim;
  RegisterSim(app, g, &sim);
  runners.emplace_back(app.get_subcommand("sim"), sim);
  RegisterPlaceholders(app, &runners);

  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    if (e.get_exit_code() == 0) return app.exit(e);  // --help
    return Fail(e.what());
  }

  auto logger = spdlog::stderr_color_mt("scadas");
  spdlog::set_default_logger(logger);
  spdlog::set_level(spdlog::level::from_str(g.log_level));

  for (auto& [sub, run] : runners) {
    if (sub->parsed()) return run();
  }
  return Fail("no subcommand given (see --help)");
}
