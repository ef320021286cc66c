// scadas doctor: probe the configured model server once and say what works
// and what the agent will do about what does not.
#include <iostream>
#include <nlohmann/json.hpp>

#include "cli_common.hpp"
#include "scadas/backends/openai/server_probe.hpp"
#include "support/chat_test_server.hpp"
#include "support/server_variants.hpp"

namespace scadas::cli {
namespace {

struct DoctorOptions {
  std::string test_server;  // a loopback test double instead of the configured server
  long timeout_ms = 15000;
};

int RunDoctor(const GlobalOptions& g, const DoctorOptions& o) {
  if (g.backend != "openai") {
    std::string msg = "the local backend uses no model server; nothing to probe "
                      "(scadas doctor --backend openai probes the configured one)";
    if (g.json) {
      std::cout << nlohmann::json({{"backend", g.backend}, {"checks", nlohmann::json::array()},
                                   {"note", msg}})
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
  if (g.json) {
    nlohmann::json j = report;
    if (!o.test_server.empty()) j["test_server"] = o.test_server;
    std::cout << j.dump() << "\n";
  } else {
    if (!o.test_server.empty()) std::cout << "test server: " << o.test_server << "\n";
    std::cout << FormatProbeReport(report);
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
  *run = [&g, o] { return RunDoctor(g, *o); };
}

}  // namespace scadas::cli
