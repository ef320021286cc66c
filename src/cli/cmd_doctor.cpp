// scadas doctor: probe the configured model server once and say what works
// and what the agent will do about what does not.
#include <chrono>
#include <cstdio>
#include <iostream>
#include <nlohmann/json.hpp>
#include <optional>

#include "cli_common.hpp"
#include "scadas/agent/agent.hpp"
#include "scadas/backends/local/local_modules.hpp"
#include "scadas/backends/openai/llm_backend.hpp"
#include "scadas/backends/openai/server_context.hpp"
#include "scadas/backends/openai/server_probe.hpp"
#include "scadas/model_server/chat_test_server.hpp"
#include "scadas/model_server/server_variants.hpp"
#include "scadas/sim/virtual_vehicle.hpp"

namespace scadas::cli {
namespace {

struct DoctorOptions {
  std::string test_server;  // a loopback test double instead of the configured server
  long timeout_ms = 15000;
  int turns = 3;
};

// A few turns as a drive has them ("what is my set speed"), through the
// agent with the turn deadline: when each first sentence came, and the
// model's standing after them (set aside when it failed them all).
struct TurnsSeen {
  std::vector<double> first_s;
  std::optional<ModelHealthReport> model;
  std::string error;
};

TurnsSeen RunTurns(const GlobalOptions& g, const LlmConfig& config, const ContextSize& cs,
                   int turns) {
  TurnsSeen seen;
  OpenAiBackendOptions o;
  o.local_modules = MakeLocalModules;
  o.config = config;
  o.turn_deadline_s = g.turn_deadline_s;
  o.context_tokens = cs.tokens;
  o.refiner_use = OpenAiBackendOptions::RefinerUse::kWhenGrammarUnsure;
  o.units = g.ParsedUnits();
  Result<OpenAiBackend> b = MakeOpenAiBackend(o);
  if (!b.ok()) {
    seen.error = b.status().message();
    return seen;
  }
  Telemetry t;
  t.speed_mph = 40;
  t.set_speed_mph = 40;
  VirtualVehicle vehicle(t);
  Agent agent(std::move(b->modules), &vehicle, nullptr, g.AgentOptionsWith(nullptr));
  for (int i = 0; i < turns; ++i) {
    TurnInput in{"what is my set speed", std::nullopt, std::nullopt};
    in.on_sentence = [](const std::string&) {};
    auto t0 = std::chrono::steady_clock::now();
    TurnTrace tr = agent.RunTurn(in);
    // Nothing streamed (an on-board answer): the whole reply is the first sentence.
    const double whole_s =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    seen.first_s.push_back(tr.first_sentence_ms ? *tr.first_sentence_ms / 1000 : whole_s);
    seen.model = tr.model;
  }
  return seen;
}

std::string Secs(double s) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.2f", s);
  return buf;
}

int RunDoctor(const GlobalOptions& g, const DoctorOptions& o) {
  if (g.backend != "openai") {
    std::string msg =
        "the local backend uses no model server; nothing to probe "
        "(scadas doctor --backend openai probes the configured one)";
    if (g.json) {
      std::cout << nlohmann::json(
                       {{"backend", g.backend}, {"checks", nlohmann::json::array()}, {"note", msg}})
                       .dump()
                << "\n";
    } else {
      std::cout << msg << "\n";
    }
    return kExitOk;
  }
  std::unique_ptr<testing::ChatTestServer> server;
  LlmSettings settings = g.llm;
  if (!o.test_server.empty()) {
    Result<testing::ServerVariant> v = testing::ParseServerVariant(o.test_server);
    if (!v.ok()) return Fail(v.status().message());
    server = std::make_unique<testing::ChatTestServer>(
        testing::VariantHandler(*v, std::make_shared<testing::ScriptedChatModel>()));
    settings.base_url = server->base_url();
  }
  Result<LlmConfig> config = LlmConfigFromEnv(settings);
  if (!config.ok()) return Fail(config.status().message());
  config->timeout_ms = o.timeout_ms;
  ProbeReport report = ProbeServer(*config);
  ContextSize cs = g.context_tokens > 0 ? ContextSize{g.context_tokens, "setting"}
                                        : DiscoverContextSize(*config);
  TurnsSeen turns;
  if (report.usable() && o.turns > 0) turns = RunTurns(g, *config, cs, o.turns);
  if (g.json) {
    nlohmann::json j = report;
    if (!o.test_server.empty()) j["test_server"] = o.test_server;
    j["context"] = {{"tokens", cs.tokens > 0 ? nlohmann::json(cs.tokens) : nlohmann::json()},
                    {"source", cs.source}};
    j["turn_deadline_s"] = g.turn_deadline_s;
    j["turns_first_sentence_s"] = turns.first_s;
    if (turns.model) j["model"] = *turns.model;
    std::cout << j.dump() << "\n";
  } else {
    if (!o.test_server.empty()) std::cout << "test server: " << o.test_server << "\n";
    std::cout << FormatProbeReport(report);
    std::cout << "  context      "
              << (cs.tokens > 0 ? std::to_string(cs.tokens) + " tokens (" + cs.source +
                                      ") -> each prompt is fitted to it with room for the reply"
                                : std::string("not told (no /props or /api/show) -> the "
                                              "module budgets as they are; a context error "
                                              "teaches it"))
              << "\n";
    if (!turns.first_s.empty()) {
      std::string firsts;
      for (double f : turns.first_s) firsts += (firsts.empty() ? "" : ", ") + Secs(f);
      std::cout << "  deadline     " << Secs(g.turn_deadline_s) << " s: " << turns.first_s.size()
                << " turns, first sentence after " << firsts << " s\n";
    }
    if (turns.model) {
      const ModelHealthReport& m = *turns.model;
      if (m.standing == ModelStanding::kSetAside) {
        std::cout << "  model        SET ASIDE after " << turns.first_s.size() << " bad turns ("
                  << m.last_trouble
                  << ")\n               -> answered on board, probed in the background, taken "
                     "back when it answers well\n";
      } else {
        std::cout << "  model        in use (" << m.bad_turns_in_a_row << " bad turns in a row)\n";
      }
    }
    if (!turns.error.empty()) std::cout << "  turns        " << turns.error << "\n";
  }
  // The probe ran; a server the agent cannot use is its finding, exit 1.
  return report.usable() ? kExitOk : 1;
}

}  // namespace

void RegisterDoctor(CLI::App& app, const GlobalOptions& g, Runner* run) {
  auto o = std::make_shared<DoctorOptions>();
  CLI::App* sub = app.add_subcommand(
      "doctor",
      "Probe the model server once (--backend openai): reachable, models, tools, JSON schema, "
      "images, streaming, round-trip time; and what the agent does about what does not work");
  sub->add_option("--test-server", o->test_server,
                  "Probe a loopback test double instead of the configured server: " +
                      JoinNames(testing::ServerVariantNames()));
  sub->add_option("--timeout-ms", o->timeout_ms, "Per request")
      ->check(CLI::Range(100L, 600000L))
      ->capture_default_str();
  sub->add_option("--turns", o->turns,
                  "Turns run through the agent with the turn deadline after the probe (0: none)")
      ->check(CLI::Range(0, 50))
      ->capture_default_str();
  *run = [&g, o] { return RunDoctor(g, *o); };
}

}  // namespace scadas::cli
