// scadas test-server: the scripted Chat Completions test double, served on a
// loopback port until Ctrl-C, so the openai backend can be tried (and the
// browser test can stream a reply to the page) with no model anywhere. The
// same server the tests, `eval` and `doctor --test-server` run in-process.
#include <chrono>
#include <exception>
#include <iostream>
#include <memory>
#include <nlohmann/json.hpp>

#include "cli_common.hpp"
#include "scadas/model_server/chat_test_server.hpp"
#include "scadas/model_server/server_variants.hpp"
#include "stop_signals.hpp"

namespace scadas::cli {
namespace {

struct TestServerOptions {
  int port = 0;
  std::string variant = "full";
  bool paper_pace = false;
};

int RunTestServer(const GlobalOptions& g, const TestServerOptions& o) {
  Result<testing::ServerVariant> v = testing::ParseServerVariant(o.variant);
  if (!v.ok()) return Fail(v.status().message());
  if (o.paper_pace && *v != testing::ServerVariant::kFull)
    return Fail("--paper-pace paces the full server only (leave out --variant " + o.variant + ")");
  InstallStopSignals();
  auto model = std::make_shared<testing::ScriptedChatModel>();
  testing::ChatTestServer::Handler handler = o.paper_pace
                                                 ? testing::PacedHandler(model, testing::Pace{})
                                                 : testing::VariantHandler(*v, model);
  std::unique_ptr<testing::ChatTestServer> server;
  try {
    server = std::make_unique<testing::ChatTestServer>(std::move(handler),
                                                       static_cast<unsigned short>(o.port));
  } catch (const std::exception& e) {
    return Fail("cannot listen on 127.0.0.1:" + std::to_string(o.port) + ": " + e.what());
  }
  const std::string pace =
      o.paper_pace ? "the paper's pace (first token 0.5 s, then 30 tokens/s)" : "no delay";
  if (g.json) {
    std::cout << nlohmann::json({{"base_url", server->base_url()},
                                 {"variant", o.variant},
                                 {"paper_pace", o.paper_pace}})
                     .dump()
              << std::endl;
  } else {
    std::cout << "scadas test-server: listening on " << server->base_url() << " (" << o.variant
              << ", " << pace << "); Ctrl-C stops it\n"
              << "  try: build/scadas --backend openai --base-url " << server->base_url() << " chat"
              << std::endl;
  }
  while (!WaitForStop(std::chrono::milliseconds(500))) {
  }
  std::cerr << "scadas test-server: stopped (" << StopSignalName() << ") after "
            << server->requests().size() << " requests\n";
  return kExitOk;
}

}  // namespace

void RegisterTestServer(CLI::App& app, const GlobalOptions& g, Runner* run) {
  auto o = std::make_shared<TestServerOptions>();
  CLI::App* sub = app.add_subcommand(
      "test-server",
      "Serve the scripted test model over HTTP (Chat Completions, streaming included) on "
      "127.0.0.1, to try --backend openai with no model; Ctrl-C stops it");
  sub->add_option("--port", o->port, "Port (0: any free one, printed)")
      ->check(CLI::Range(0, 65535))
      ->capture_default_str();
  sub->add_option("--variant", o->variant,
                  "How the server differs from OpenAI: " + JoinNames(testing::ServerVariantNames()))
      ->capture_default_str();
  sub->add_flag("--paper-pace", o->paper_pace,
                "Answer at the paper's pace: the first token after 0.5 s, then 30 tokens/s");
  *run = [&g, o] { return RunTestServer(g, *o); };
}

}  // namespace scadas::cli
