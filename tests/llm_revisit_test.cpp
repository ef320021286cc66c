// A revisit against a slow model: the scene memory answers for the camera
// (no vision call) and the refinement cache for the refiner, so the turn
// waits for the responder alone. Measured beside the paper's sequential
// chain in one run, with the fixed model delays.
#include <gtest/gtest.h>
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <filesystem>

#include "scadas/agent/agent.hpp"
#include "scadas/backends/local/local_modules.hpp"
#include "scadas/backends/openai/llm_backend.hpp"
#include "scadas/backends/openai/llm_client.hpp"
#include "scadas/memory/scene_memory.hpp"
#include "scadas/model_server/chat_test_server.hpp"
#include "scadas/model_server/scripted_chat_model.hpp"
#include "scadas/sim/camera_renderer.hpp"
#include "scadas/sim/virtual_vehicle.hpp"

namespace scadas {
namespace {

namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;
using testing::CannedReply;
using testing::ChatTestServer;
using testing::ModuleOf;
using testing::ReceivedRequest;

constexpr double kTextDelayS = 1.5;  // the paper's text modules took 1-3 s
constexpr double kVisionDelayS = 8;  // and its vision call 8-17 s

double SecondsSince(Clock::time_point t0) {
  return std::chrono::duration<double>(Clock::now() - t0).count();
}

// Sends `requests` one after another, as the paper's chain ran its modules.
double PaperChainSeconds(const std::string& base_url,
                         const std::vector<ReceivedRequest>& requests) {
  LlmConfig c;
  c.base_url = base_url;
  c.api_key = "test-double";
  c.max_retries = 0;
  c.timeout_ms = 30'000;
  std::unique_ptr<LlmClient> client = MakeHttpLlmClient(c);
  auto t0 = Clock::now();
  for (const ReceivedRequest& req : requests) {
    nlohmann::json body = req.Json();
    ChatRequest r;
    r.module = ModuleOf(body);
    r.messages = body["messages"];
    if (body.contains("tools")) r.tools = body["tools"];
    if (body.contains("tool_choice")) r.tool_choice = body["tool_choice"];
    if (body.contains("response_format")) r.response_format = body["response_format"];
    r.max_tokens = body.value("max_tokens", 300);
    EXPECT_TRUE(client->Complete(r).ok()) << r.module;
  }
  return SecondsSince(t0);
}

TEST(OpenAiRevisit, AMemoryHitTurnTakesUnderAQuarterOfThePaperChain) {
  testing::ScriptedChatModel model;
  ChatTestServer server([&](const ReceivedRequest& r) {
    CannedReply reply = model(r);
    reply.delay_s = ModuleOf(r.Json()) == "vision" ? kVisionDelayS : kTextDelayS;
    return reply;
  });
  OpenAiBackendOptions o;
  o.local_modules = MakeLocalModules;
  o.config.base_url = server.base_url();
  o.config.api_key = "test-double";
  o.config.max_retries = 0;
  o.config.timeout_ms = 30'000;
  o.config.sleep = [](double) {};
  o.turn_deadline_s = 0;  // the model's own latency is measured, not the deadline's
  Result<OpenAiBackend> backend = MakeOpenAiBackend(o);
  ASSERT_TRUE(backend.ok()) << backend.status().ToString();

  fs::path dir = fs::temp_directory_path() / ("scadas_revisit_" + std::to_string(getpid()));
  fs::remove_all(dir);
  fs::create_directories(dir);
  Result<std::unique_ptr<SceneMemory>> memory =
      SceneMemory::Open(SceneMemoryOptions{}, (dir / "memory.db").string());
  ASSERT_TRUE(memory.ok()) << memory.status().ToString();

  // A foggy highway place, and the same view on a later lap (the renderer's
  // random streaks and colours redrawn).
  Result<SyntheticFrame> place = SyntheticScenarioFrame("highway", Weather::kFog, false, 0);
  ASSERT_TRUE(place.ok());
  Result<RenderedFrame> first = RenderCameraFrame(place->view);
  CameraView later = place->view;
  later.seed = 777;
  Result<RenderedFrame> again = RenderCameraFrame(later);
  ASSERT_TRUE(first.ok() && again.ok());

  VirtualVehicle vehicle(place->ego);
  AgentOptions ao;
  ao.memory = memory->get();
  Agent agent(std::move(backend->modules), &vehicle, backend->vision.get(), ao);
  const std::string ask = "could you recommend a safe speed for this road";

  auto t0 = Clock::now();
  TurnTrace visit = agent.RunTurn({ask, std::nullopt, first->jpeg});
  double first_s = SecondsSince(t0);
  std::vector<ReceivedRequest> first_requests = server.requests();
  ASSERT_EQ(visit.scene_source, "vision");
  ASSERT_TRUE(visit.proposal.has_value()) << visit.response;

  TurnTrace decided = agent.RunTurn({"make it 15 instead", std::nullopt, std::nullopt});
  ASSERT_TRUE(decided.command.has_value()) << decided.response;
  ASSERT_TRUE(decided.command->ok);

  // Around the loop and back to the same spot.
  ASSERT_TRUE(
      vehicle
          .Override(
              {{"edge", place->ego.edge}, {"lane", place->ego.lane}, {"pos_m", place->ego.pos_m}})
          .ok());
  size_t before = server.requests().size();
  t0 = Clock::now();
  TurnTrace revisit = agent.RunTurn({ask, std::nullopt, again->jpeg});
  double revisit_s = SecondsSince(t0);
  std::vector<ReceivedRequest> all = server.requests();
  int revisit_vision_calls = 0;
  for (size_t i = before; i < all.size(); ++i)
    revisit_vision_calls += ModuleOf(all[i].Json()) == "vision";

  // The paper's chain for the same question: every module's call, in turn.
  double chain_s = PaperChainSeconds(server.base_url(), first_requests);
  std::printf(
      "[ figures  ] first visit %.2f s (%zu calls), revisit %.2f s (%zu calls, vision %d), "
      "paper-style sequential chain %.2f s; revisit / chain = %.2f\n",
      first_s, first_requests.size(), revisit_s, all.size() - before, revisit_vision_calls, chain_s,
      revisit_s / chain_s);

  EXPECT_EQ(revisit.scene_source, "memory");
  EXPECT_EQ(revisit_vision_calls, 0);
  ASSERT_TRUE(revisit.proposal.has_value()) << revisit.response;
  EXPECT_EQ(revisit.proposal->arguments["speed"], 15) << "the driver's choice here is not kept";
  ASSERT_TRUE(revisit.scene.has_value());
  EXPECT_EQ(revisit.scene->weather, Weather::kFog);
  EXPECT_LT(revisit_s, chain_s / 4);
  EXPECT_GT(chain_s, kVisionDelayS + 2 * kTextDelayS - 0.5);  // the chain really waited

  memory->reset();
  fs::remove_all(dir);
}

}  // namespace
}  // namespace scadas
