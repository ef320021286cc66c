// scadas: the command line. Thin: parse, pick the subcommand, run it.
#include <spdlog/sinks/stdout_color_sinks.h>
#include <spdlog/spdlog.h>

#include <iostream>

#include "cli_common.hpp"
#include "scadas/backends/local/local_modules.hpp"
#include "scadas/backends/openai/llm_backend.hpp"
#include "scadas/fleet/fleet_url.hpp"
#include "scadas/vision/local_scene_analyzer.hpp"

namespace scadas::cli {

int Fail(const std::string& message) {
  std::cerr << "scadas: error: " << message << "\n";
  return kExitBadInput;
}

std::string JoinNames(const std::vector<std::string>& names) {
  std::string all;
  for (const std::string& n : names) all += (all.empty() ? "" : ", ") + n;
  return all;
}

Result<ReasoningBackend> MakeReasoningBackend(const GlobalOptions& g) {
  ReasoningBackend b;
  if (g.backend == "local") {
    b.modules = MakeLocalModules();
    b.vision = MakeLocalSceneAnalyzer();
    return b;
  }
  OpenAiBackendOptions o;
  o.local_modules = MakeLocalModules;
  if (g.replay_llm_dir.empty()) {
    Result<LlmConfig> config = LlmConfigFromEnv(g.llm);
    if (!config.ok()) return config.status();
    o.config = *config;
  }
  o.config.stream = !g.no_stream;
  if (g.refiner_model == "when-unsure")
    o.refiner_use = OpenAiBackendOptions::RefinerUse::kWhenGrammarUnsure;
  o.history = g.history == "unbounded" ? HistoryMode::kUnbounded : HistoryMode::kBounded;
  o.prompts_dir = g.prompts_dir;
  o.record_dir = g.record_dir;
  o.replay_dir = g.replay_llm_dir;
  o.units = g.ParsedUnits();
  o.turn_deadline_s = g.turn_deadline_s;
  o.context_tokens = g.context_tokens;
  o.discover_context = true;
  o.local_vision = [] { return MakeLocalSceneAnalyzer(); };
  Result<OpenAiBackend> openai = MakeOpenAiBackend(o);
  if (!openai.ok()) return openai.status();
  b.modules = std::move(openai->modules);
  b.vision = std::move(openai->vision);
  return b;
}

// A --driver or --vehicle value: the id rows carry into the fleet, so a
// plain word (no spaces, quotes or slashes to escape anywhere).
CLI::Validator IdName() {
  return CLI::Validator(
      [](std::string& v) -> std::string {
        const bool ok = !v.empty() && v.size() <= 64 &&
                        v.find_first_not_of(
                            "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz"
                            "0123456789_.-") == std::string::npos;
        return ok ? "" : "'" + v + "' is not a valid id: use 1-64 letters, digits, '_', '.' or '-'";
      },
      "NAME");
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
  app.add_option("--memory", g.memory_path,
                 "Scene memory database file (default $XDG_DATA_HOME/scadas/memory.db or "
                 "~/.local/share/scadas/memory.db, created on first use)");
  app.add_flag("--no-memory", g.no_memory,
               "Run the agent without scene memory (nothing recalled or recorded)");
  app.add_option("--driver", g.driver,
                 "Who is at the wheel: the scene memory records their choices and answers "
                 "revisits and \"what did I choose\" from theirs alone (1-64 of A-Z a-z 0-9 _ . -)")
      ->check(IdName())
      ->envname("SCADAS_DRIVER")
      ->capture_default_str();
  app.add_option("--vehicle", g.vehicle,
                 "This car's id in the fleet (default: the memory database's own, random when "
                 "it was created; `scadas memory stats` shows it)")
      ->check(IdName())
      ->envname("SCADAS_VEHICLE");
  app.add_option("--fleet", g.fleet_url,
                 "Fleet database, postgresql://user@host:port/db: this car's memory replicates "
                 "there in the background (the password from PGPASSWORD, PGPASSFILE or "
                 "SCADAS_FLEET_PASSWORD_FILE, never printed)")
      ->envname(scadas::kFleetUrlEnv);
  app.add_flag("--always-look", g.always_look,
               "Call vision on every scene question, even when the scene memory holds this very "
               "view (by default a matching view's stored facts are reused and vision is skipped)");
  app.add_option("--units", g.units, "Units spoken and shown")
      ->check(CLI::IsMember({"imperial", "metric"}))
      ->capture_default_str();
  app.add_option("--record", g.record_dir,
                 "openai backend: save every model request/response in DIR");
  app.add_option("--replay-llm", g.replay_llm_dir,
                 "openai backend: answer model calls from a recording made with --record")
      ->check(CLI::ExistingDirectory);
  app.add_option("--history", g.history,
                 "openai backend: prompt history kept inside a token budget, or all of it (the "
                 "paper's way)")
      ->check(CLI::IsMember({"bounded", "unbounded"}))
      ->capture_default_str();
  app.add_option("--prompts", g.prompts_dir,
                 "openai backend: a directory of prompt files overriding the built-in prompts/")
      ->check(CLI::ExistingDirectory);
  app.add_flag("--no-stream", g.no_stream,
               "openai backend: ask for whole replies instead of streaming them (by default a "
               "reply is streamed and passed on sentence by sentence once the guard clears it)");
  app.add_option("--refiner-model", g.refiner_model,
                 "openai backend: ask the model to read only the requests the local grammar is "
                 "not sure of (when-unsure: one call less on most turns, the first word about 2 s "
                 "sooner), or every request (always, the paper's chain)")
      ->check(CLI::IsMember({"always", "when-unsure"}))
      ->capture_default_str();
  app.add_option("--model", g.llm.model, "openai backend: the model name (default gpt-4o)")
      ->envname("SCADAS_MODEL");
  app.add_option("--base-url", g.llm.base_url,
                 "openai backend: the Chat Completions server, /v1 included (default the public "
                 "OpenAI API; API keys are read from the environment only)")
      ->envname("OPENAI_BASE_URL");
  app.add_option("--turn-deadline", g.turn_deadline_s,
                 "openai backend: seconds from the end of the driver's words to the start of "
                 "the answer; a module whose model has not answered by then is answered on "
                 "board (0: no deadline)")
      ->check(CLI::Range(0.0, 600.0))
      ->capture_default_str();
  app.add_option("--context-tokens", g.context_tokens,
                 "openai backend: the server's context size in tokens; prompts are fitted to it "
                 "(0: ask the server, llama.cpp's /props or Ollama's /api/show)")
      ->check(CLI::Range(0, 10000000))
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
  RegisterMemory(app, g, &runners);
  RegisterFleet(app, g, &runners);
  RegisterVision(app, g, &vision);
  runners.emplace_back(app.get_subcommand("vision"), vision);
  Runner listen;
  RegisterListen(app, g, &listen);
  runners.emplace_back(app.get_subcommand("listen"), listen);
  Runner sim;
  RegisterSim(app, g, &sim);
  runners.emplace_back(app.get_subcommand("sim"), sim);
  Runner demo;
  RegisterDemo(app, g, &demo);
  runners.emplace_back(app.get_subcommand("demo"), demo);
  RegisterServe(app, g, &runners);
  Runner eval;
  RegisterEval(app, g, &eval);
  runners.emplace_back(app.get_subcommand("eval"), eval);
  Runner doctor;
  RegisterDoctor(app, g, &doctor);
  runners.emplace_back(app.get_subcommand("doctor"), doctor);
  Runner test_server;
  RegisterTestServer(app, g, &test_server);
  runners.emplace_back(app.get_subcommand("test-server"), test_server);

  if (scadas::Status s = UseConfigFile(app); !s.ok()) return Fail(s.message());
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    if (e.get_exit_code() == 0) return app.exit(e);  // --help
    // "scadas fly" or "scadas --bogus": CLI11 only says a subcommand is
    // required; name the word or the flag it could not place.
    bool no_subcommand = std::string(e.what()).find("subcommand is required") != std::string::npos;
    for (int i = 1; no_subcommand && i < argc; ++i) {
      std::string word = argv[i];
      if (word.size() > 1 && word[0] == '-') {
        const CLI::Option* opt = app.get_option_no_throw(word.substr(0, word.find('=')));
        if (!opt) return Fail("unknown option '" + word + "' (see --help)");
        // A global option's value ("--memory x.db") is not a subcommand.
        if (word.find('=') == std::string::npos && opt->get_expected_min() > 0) ++i;
        continue;
      }
      bool known = false;
      for (auto& [sub, run] : runners) known |= sub->get_name() == word;
      if (!known) return Fail("unknown subcommand '" + word + "' (see --help)");
      break;
    }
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
