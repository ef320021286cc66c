// scadas serve over real loopback sockets: the HTTP API, WebSocket messages,
// bad input, size limits, two clients seeing one vehicle, Origin and token.
#include "scadas/server/server.hpp"

#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdint>
#include <filesystem>
#include <thread>

#include "scadas/backends/local/local_modules.hpp"
#include "scadas/sim/virtual_vehicle.hpp"
#include "scadas/speech/pocketsphinx_recognizer.hpp"
#include "scadas/speech/speech_synthesizer.hpp"
#include "scadas/speech/test_audio.hpp"
#include "server_fixture.hpp"

namespace {

using namespace scadas;
using namespace scadas::test;

TEST_F(ServerTest, PortZeroBindsAFreePortAndTheUrlNamesIt) {
  StartServer();
  EXPECT_GT(port_, 0);
  EXPECT_EQ(server_->url(), "http://127.0.0.1:" + std::to_string(port_) + "/");
}

TEST_F(ServerTest, ServesTheEmbeddedPage) {
  StartServer();
  HttpResult page = Get("/");
  EXPECT_EQ(page.status, 200);
  EXPECT_NE(page.content_type.find("text/html"), std::string::npos);
  EXPECT_NE(page.body.find("app.js"), std::string::npos);
  HttpResult js = Get("/app.js");
  EXPECT_EQ(js.status, 200);
  EXPECT_NE(js.content_type.find("javascript"), std::string::npos);
  EXPECT_NE(js.body.find("WebSocket"), std::string::npos);
  EXPECT_EQ(Get("/style.css").status, 200);
  ExpectErrorShape(Get("/no/such/file"), 404, "not_found_error");
  ExpectErrorShape(Get("/api/nothing"), 404, "not_found_error");
}

TEST_F(ServerTest, TurnOverHttpProposesThenConfirmAppliesTheSetSpeed) {
  StartServer();
  HttpResult r = Post("/api/turn", json{{"utterance", kAsk}}.dump());
  ASSERT_EQ(r.status, 200) << r.body;
  json t = r.Json();
  EXPECT_EQ(t["turn"], 1);
  EXPECT_EQ(t["metadata"]["intent"], "recommend_speed");
  ASSERT_TRUE(t["proposal"].is_object()) << r.body;
  EXPECT_EQ(t["proposal"]["name"], "set_speed");
  const double proposed = t["proposal"]["arguments"]["speed"].get<double>();
  EXPECT_TRUE(t["modules"].contains("refiner"));
  EXPECT_TRUE(t["command"].is_null());

  json state = Get("/api/state").Json();
  ASSERT_TRUE(state["pending"].is_object()) << state.dump();
  EXPECT_EQ(state["pending"]["turn"], 1);
  EXPECT_EQ(state["history"].size(), 1u);
  EXPECT_EQ(state["info"]["mode"], "virtual");

  HttpResult c = Post("/api/confirm", json{{"turn", 1}}.dump());
  ASSERT_EQ(c.status, 200) << c.body;
  json ct = c.Json();
  ASSERT_TRUE(ct["command"].is_object()) << c.body;
  EXPECT_TRUE(ct["command"]["ok"].get<bool>());
  state = Get("/api/state").Json();
  EXPECT_TRUE(state["pending"].is_null());
  EXPECT_DOUBLE_EQ(state["telemetry"]["set_speed_mph"].get<double>(), proposed);
}

TEST_F(ServerTest, BadHttpInputGetsOneErrorShapeAndTheSessionKeepsWorking) {
  StartServer();
  ExpectErrorShape(Post("/api/turn", "this is not json"), 400, "invalid_request_error");
  ExpectErrorShape(Post("/api/turn", "[1,2,3]"), 400, "invalid_request_error");
  ExpectErrorShape(Post("/api/turn", R"({"utterance": 42})"), 400, "invalid_request_error");
  ExpectErrorShape(Post("/api/turn", R"({"utterance": "   "})"), 400, "invalid_request_error");
  ExpectErrorShape(Post("/api/turn", json{{"utterance", std::string(5000, 'a')}}.dump()), 400,
                   "invalid_request_error");
  ExpectErrorShape(Post("/api/turn", json{{"utterance", std::string(200 * 1024, 'a')}}.dump()), 413,
                   "payload_too_large");
  ExpectErrorShape(Get("/api/turn"), 405, "invalid_request_error");
  ExpectErrorShape(Post("/api/confirm", ""), 409, "conflict_error");
  ExpectErrorShape(Post("/api/cancel", "{}"), 409, "conflict_error");
  ExpectErrorShape(Get("/api/memory/audit"), 503, "unavailable_error");
  ExpectErrorShape(Get("/api/frame.jpg"), 404, "not_found_error");
  // Invalid UTF-8 in the words: an answer, not a crash.
  HttpResult odd = Post("/api/turn", "{\"utterance\": \"speed \xff\xfe please\"}");
  EXPECT_TRUE(odd.status == 200 || odd.status == 400) << odd.status;
  HttpResult ok = Post("/api/turn", json{{"utterance", kAsk}}.dump());
  EXPECT_EQ(ok.status, 200) << ok.body;
}

TEST_F(ServerTest, TheVirtualCarsSignalsAreSetAndReadOverTheApi) {
  StartServer();
  json state = Get("/api/state").Json();
  EXPECT_FALSE(state["telemetry"].contains("wipers")) << "unknown until told: not \"off\"";
  HttpResult r =
      Post("/api/signals",
           json{{"wipers", "high"}, {"fog_lights", true}, {"outside_temp_c", 3.5}}.dump());
  ASSERT_EQ(r.status, 200) << r.body;
  EXPECT_EQ(r.Json()["telemetry"]["wipers"], "high") << r.body;
  state = Get("/api/state").Json();
  EXPECT_EQ(state["telemetry"]["wipers"], "high");
  EXPECT_EQ(state["telemetry"]["fog_lights"], true);
  EXPECT_EQ(state["telemetry"]["outside_temp_c"], 3.5);
  // The turn's trace carries them too.
  json t = Post("/api/turn", json{{"utterance", kAsk}}.dump()).Json();
  EXPECT_EQ(t["context"]["telemetry"]["wipers"], "high") << t.dump();
  ExpectErrorShape(Post("/api/signals", R"({"wipers": "sideways"})"), 400, "invalid_request_error");
  ExpectErrorShape(Post("/api/signals", R"({"fog_lights": 1})"), 400, "invalid_request_error");
  EXPECT_EQ(Get("/api/state").Json()["telemetry"]["wipers"], "high");  // nothing stored is lost
}

TEST_F(ServerTest, ConfirmingAProposalThatIsNoLongerPendingIsRefused) {
  StartServer();
  ASSERT_EQ(Post("/api/turn", json{{"utterance", kAsk}}.dump()).status, 200);
  ASSERT_EQ(Post("/api/turn", json{{"utterance", kAsk}}.dump()).status,
            200);  // turn 2 proposes again
  json state = Get("/api/state").Json();
  ASSERT_TRUE(state["pending"].is_object());
  EXPECT_EQ(state["pending"]["turn"], 2);
  ExpectErrorShape(Post("/api/confirm", json{{"turn", 1}}.dump()), 409, "conflict_error");
  // 2^32 + 2 is not turn 2 (narrowed to int it would be).
  ExpectErrorShape(Post("/api/confirm", R"({"turn": 4294967298})"), 400, "invalid_request_error");
  ExpectErrorShape(Post("/api/confirm", R"({"turn": 2.5})"), 400, "invalid_request_error");
  EXPECT_TRUE(Get("/api/state").Json()["pending"].is_object());  // still waiting
  HttpResult c = Post("/api/cancel", json{{"turn", 2}}.dump());
  ASSERT_EQ(c.status, 200) << c.body;
  EXPECT_EQ(c.Json()["metadata"]["intent"], "reject");
  EXPECT_TRUE(Get("/api/state").Json()["pending"].is_null());
}

TEST_F(ServerTest, WebSocketTurnIsBroadcastAndTwoClientsSeeTheSameSetSpeed) {
  StartServer();
  WsClient a(port_), b(port_);
  ASSERT_TRUE(a.ok()) << a.error().message();
  ASSERT_TRUE(b.ok()) << b.error().message();
  json ha = a.NextOf("hello"), hb = b.NextOf("hello");
  ASSERT_FALSE(ha.is_null());
  ASSERT_FALSE(hb.is_null());
  EXPECT_NE(ha["client"], hb["client"]);
  EXPECT_DOUBLE_EQ(ha["telemetry"]["set_speed_mph"].get<double>(), 30);

  auto t0 = std::chrono::steady_clock::now();
  a.SendJson({{"type", "utterance"}, {"text", kAsk}, {"id", "q1"}});
  json ta = a.NextOf("turn");
  const double ms =
      std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
  json tb = b.NextOf("turn");
  ASSERT_FALSE(ta.is_null());
  ASSERT_FALSE(tb.is_null());
  EXPECT_EQ(ta["id"], "q1");
  EXPECT_EQ(ta["trace"], tb["trace"]);
  ASSERT_TRUE(ta["pending"].is_object());
  EXPECT_EQ(ta["pending"], tb["pending"]);
  const double proposed = ta["pending"]["arguments"]["speed"].get<double>();
  RecordProperty("ws_turn_ms", std::to_string(ms));
  std::printf("WebSocket recommendation turn, send to reply: %.2f ms\n", ms);

  // A turn number past int is not that turn wrapped around: refused, nothing acts.
  b.SendJson({{"type", "confirm"},
              {"turn", ta["pending"]["turn"].get<std::int64_t>() + (std::int64_t{1} << 32)}});
  json wrapped = b.NextOf("error");
  ASSERT_FALSE(wrapped.is_null());
  EXPECT_EQ(wrapped["error"]["type"], "invalid_request_error") << wrapped.dump();

  // B presses Confirm for A's proposal: both see the new set speed.
  b.SendJson({{"type", "confirm"}, {"turn", ta["pending"]["turn"]}});
  json cb = b.NextOf("turn");
  ASSERT_FALSE(cb.is_null());
  ASSERT_TRUE(cb["trace"]["command"].is_object()) << cb.dump();
  EXPECT_TRUE(cb["trace"]["command"]["ok"].get<bool>());
  EXPECT_TRUE(cb["pending"].is_null());
  for (WsClient* c : {&a, &b}) {
    json tel;
    for (int i = 0; i < 20; ++i) {
      tel = c->NextOf("telemetry");
      ASSERT_FALSE(tel.is_null());
      if (tel["telemetry"]["set_speed_mph"] == proposed) break;
    }
    EXPECT_DOUBLE_EQ(tel["telemetry"]["set_speed_mph"].get<double>(), proposed);
    EXPECT_TRUE(tel["pending"].is_null());
  }
  // A page connecting later is shown the dialogue so far.
  WsClient late(port_);
  json hl = late.NextOf("hello");
  ASSERT_EQ(hl["history"].size(), 2u);
  EXPECT_EQ(hl["clients"], 3);
}

// A refiner that never hears a confirmation in words: "yes" is unclear to it.
class DeafToYesRefiner final : public Refiner {
 public:
  Result<RefinedQuery> Refine(std::string_view utterance, const RefinerContext& ctx) override {
    Result<RefinedQuery> q = grammar_->Refine(utterance, ctx);
    if (q.ok() && q->metadata.intent == Intent::kConfirm) {
      q->metadata = Metadata{};
      q->metadata.clarification = "Sorry, could you say that another way?";
    }
    return q;
  }

 private:
  std::unique_ptr<Refiner> grammar_ = MakeLocalRefiner();
};

// The page's Confirm button reaches the agent as a press, not as the word
// "yes": with a refiner that cannot hear "yes", a spoken yes applies nothing
// and the button still applies the proposal, through the real server.
TEST_F(ServerTest, TheConfirmButtonActuatesWithoutBeingHeardAsWords) {
  AgentModules modules = MakeLocalModules();
  modules.refiner = std::make_unique<DeafToYesRefiner>();
  StartServer({}, nullptr, std::move(modules));
  WsClient page(port_);
  ASSERT_FALSE(page.NextOf("hello").is_null());
  page.SendJson({{"type", "utterance"}, {"text", kAsk}});
  json ask = page.NextOf("turn");
  ASSERT_TRUE(ask["pending"].is_object()) << ask.dump();
  const double proposed = ask["pending"]["arguments"]["speed"].get<double>();

  page.SendJson({{"type", "utterance"}, {"text", "yes"}});
  json said = page.NextOf("turn");
  EXPECT_TRUE(said["trace"]["command"].is_null()) << said.dump();
  ASSERT_TRUE(said["pending"].is_object());  // still waiting for the driver

  page.SendJson({{"type", "confirm"}, {"turn", said["pending"]["turn"]}, {"id", "button"}});
  json pressed = page.NextOf("turn");
  ASSERT_FALSE(pressed.is_null());
  EXPECT_EQ(pressed["id"], "button");
  EXPECT_EQ(pressed["input"], "confirm");
  EXPECT_EQ(pressed["trace"]["metadata"]["intent"], "confirm");
  ASSERT_TRUE(pressed["trace"]["command"].is_object()) << pressed.dump();
  EXPECT_TRUE(pressed["trace"]["command"]["ok"].get<bool>());
  EXPECT_TRUE(pressed["pending"].is_null());
  json state = Get("/api/state").Json();
  EXPECT_DOUBLE_EQ(state["telemetry"]["set_speed_mph"].get<double>(), proposed);

  // The same over HTTP: ask, then POST /api/confirm.
  ASSERT_EQ(Post("/api/turn", json{{"utterance", "set the speed to 25"}}.dump()).status, 200);
  HttpResult c = Post("/api/confirm", "");
  ASSERT_EQ(c.status, 200) << c.body;
  EXPECT_TRUE(c.Json()["command"]["ok"].get<bool>()) << c.body;
  EXPECT_DOUBLE_EQ(Get("/api/state").Json()["telemetry"]["set_speed_mph"].get<double>(), 25);
}

TEST_F(ServerTest, BadWebSocketMessagesGetErrorsAndTheConnectionKeepsWorking) {
  StartServer();
  WsClient c(port_);
  ASSERT_TRUE(c.ok());
  ASSERT_FALSE(c.NextOf("hello").is_null());
  auto expect_error = [&](const std::string& what, const std::string& type) {
    json e = c.NextOf("error");
    ASSERT_FALSE(e.is_null()) << what;
    EXPECT_EQ(e["error"]["type"], type) << what << ": " << e.dump();
    EXPECT_FALSE(e["error"]["message"].get<std::string>().empty());
  };
  c.SendText("not json at all {");
  expect_error("non-JSON", "invalid_request_error");
  c.SendText("[1,2]");
  expect_error("array", "invalid_request_error");
  c.SendJson({{"text", "no type"}});
  expect_error("no type", "invalid_request_error");
  c.SendJson({{"type", "launch_missiles"}});
  expect_error("unknown type", "invalid_request_error");
  c.SendJson({{"type", "utterance"}, {"text", 5}});
  expect_error("wrong text type", "invalid_request_error");
  c.SendJson({{"type", "utterance"}, {"text", ""}});
  expect_error("empty", "invalid_request_error");
  c.SendJson({{"type", "confirm"}});
  expect_error("nothing pending", "conflict_error");
  c.SendJson({{"type", "confirm"}, {"turn", "one"}});
  expect_error("turn not an integer", "invalid_request_error");
  c.SendBinary(std::string(100, '\x01'));
  expect_error("binary", "invalid_request_error");
  c.SendText(std::string(200 * 1024, ' '));  // over the 64 KiB message limit
  expect_error("huge", "payload_too_large");
  c.SendJson({{"type", "ping"}, {"id", 7}});
  json pong = c.NextOf("pong");
  EXPECT_EQ(pong["id"], 7);
  c.SendJson({{"type", "utterance"}, {"text", kAsk}});
  json t = c.NextOf("turn");
  ASSERT_FALSE(t.is_null());
  EXPECT_TRUE(t["pending"].is_object());
}

// Push-to-talk: a page that drops its connection mid-utterance runs nothing
// and stores nothing (the audio was only in its buffer); the same words
// spoken whole on another page are heard and proposed on both.
TEST_F(ServerTest, PushToTalkDroppedMidUtteranceRunsNothingAndWholeIsATurn) {
  Result<std::unique_ptr<SpeechRecognizer>> ears = MakePocketSphinxRecognizer();
  ASSERT_TRUE(ears.ok()) << ears.status().message();
  Result<std::unique_ptr<SpeechSynthesizer>> tts = MakeEspeakSynthesizer();
  ASSERT_TRUE(tts.ok()) << tts.status().message();
  Result<Pcm> words = SpeakAt16k(**tts, "set the speed to twenty five", Voice{});
  ASSERT_TRUE(words.ok());
  const std::string pcm = EncodeWav(*words).substr(44);  // the samples, as the page sends them
  recognizer_ = ears->get();
  StartServer();
  WsClient b(port_);
  ASSERT_FALSE(b.NextOf("hello").is_null());
  {
    WsClient a(port_);
    ASSERT_FALSE(a.NextOf("hello").is_null());
    a.SendJson({{"type", "audio_start"}});
    ASSERT_FALSE(a.NextOf("listening").is_null());
    a.SendBinary(pcm.substr(0, pcm.size() / 2));
  }  // dropped before audio_end
  b.SendJson({{"type", "ping"}, {"id", 1}});
  for (json m = b.Next(5); !m.is_null(); m = b.Next(5)) {
    ASSERT_NE(m["type"], "heard") << m.dump();
    ASSERT_NE(m["type"], "turn") << m.dump();
    if (m["type"] == "pong") break;
  }
  json state = json::parse(Get("/api/state").body);
  EXPECT_TRUE(state["history"].empty()) << state.dump();
  EXPECT_TRUE(state["pending"].is_null()) << state.dump();

  b.SendJson({{"type", "audio_start"}});
  ASSERT_FALSE(b.NextOf("listening").is_null());
  for (size_t at = 0; at < pcm.size(); at += 3200) b.SendBinary(pcm.substr(at, 3200));  // 100 ms
  b.SendJson({{"type", "audio_end"}});
  json heard = b.NextOf("heard", 20);
  ASSERT_FALSE(heard.is_null());
  EXPECT_EQ(heard["text"], "set the speed to twenty five") << heard.dump();
  json turn = b.NextOf("turn", 20);
  ASSERT_FALSE(turn.is_null());
  EXPECT_EQ(turn["input"], "audio");
  ASSERT_TRUE(turn["pending"].is_object()) << turn.dump();
  EXPECT_EQ(turn["pending"]["arguments"]["speed"], 25);
}

// The engine queue is shared out per page: one page flooding turns hears
// "busy" for its own surplus, and another page's turn still goes through.
TEST_F(ServerTest, AFloodingPageIsToldBusyAndAnotherPageStillGetsItsTurn) {
  StartServer();
  WsClient flood(port_), other(port_);
  ASSERT_FALSE(flood.NextOf("hello").is_null());
  ASSERT_FALSE(other.NextOf("hello").is_null());
  for (int i = 0; i < 200; ++i) flood.SendJson({{"type", "utterance"}, {"text", kAsk}, {"id", i}});
  other.SendJson({{"type", "utterance"}, {"text", kAsk}, {"id", "mine"}});
  json mine;
  for (int i = 0; i < 500 && mine.is_null(); ++i) {
    json m = other.Next();
    ASSERT_FALSE(m.is_null()) << "connection lost";
    if (m.value("id", json()) == "mine") mine = m;
  }
  EXPECT_EQ(mine["type"], "turn") << mine.dump().substr(0, 300);
  int busy = 0;
  for (int i = 0; i < 1000 && busy == 0; ++i) {
    json m = flood.Next();
    ASSERT_FALSE(m.is_null()) << "connection lost";
    if (m["type"] == "error") {
      EXPECT_EQ(m["error"]["type"], "unavailable_error") << m.dump();
      ++busy;
    }
  }
  EXPECT_GT(busy, 0);
}

TEST_F(ServerTest, AMessageOverTheHardLimitClosesOnlyThatConnection) {
  StartServer();
  WsClient c(port_);
  ASSERT_FALSE(c.NextOf("hello").is_null());
  c.SendText(std::string(2 * 1024 * 1024, 'x'));
  bool closed = false;  // telemetry may still arrive first; then the close (1009)
  for (int i = 0; i < 50 && !closed; ++i) closed = c.Next(5).is_null();
  EXPECT_TRUE(closed);
  WsClient again(port_);
  ASSERT_FALSE(again.NextOf("hello").is_null());
  again.SendJson({{"type", "utterance"}, {"text", kAsk}});
  EXPECT_FALSE(again.NextOf("turn").is_null());
}

TEST_F(ServerTest, WebSocketFromAnotherSiteIsRefusedSameOriginIsAccepted) {
  StartServer();
  WsClient evil(port_, "/ws", "http://evil.example");
  EXPECT_FALSE(evil.ok());
  WsClient same(port_, "/ws", "http://127.0.0.1:" + std::to_string(port_));
  EXPECT_TRUE(same.ok()) << same.error().message();
  HttpResult post = Http(port_, http::verb::post, "/api/turn", json{{"utterance", kAsk}}.dump(),
                         {{"Origin", "http://evil.example"}});
  ExpectErrorShape(post, 403, "permission_error");
  WsClient wrong_path(port_, "/elsewhere");
  EXPECT_FALSE(wrong_path.ok());
}

TEST_F(ServerTest, TokenIsRequiredOnTheApiAndWebSocketWhenSet) {
  ServerOptions o;
  o.token = "s3cret";
  StartServer(o);
  ExpectErrorShape(Get("/api/state"), 401, "authentication_error");
  EXPECT_EQ(
      Http(port_, http::verb::get, "/api/state", "", {{"Authorization", "Bearer s3cret"}}).status,
      200);
  EXPECT_EQ(Get("/api/state?token=s3cret").status, 200);
  ExpectErrorShape(Get("/api/state?token=wrong"), 401, "authentication_error");
  EXPECT_EQ(Get("/").status, 200);  // the page itself is public; it passes ?token= on
  WsClient none(port_);
  EXPECT_FALSE(none.ok());
  WsClient with(port_, "/ws?token=s3cret");
  EXPECT_TRUE(with.ok());
}

TEST(ServerStart, BindingBeyondLoopbackNeedsAToken) {
  Result<Telemetry> start = PresetTelemetry("downtown");
  VirtualVehicle v(*start);
  Agent agent(MakeLocalModules(), &v, nullptr);
  DriveSession s;
  s.agent = &agent;
  s.vehicle = &v;
  ServerOptions o;
  o.host = "0.0.0.0";
  o.port = 0;
  Result<std::unique_ptr<Server>> r = Server::Start(s, o);
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.status().code(), Status::Code::kInvalidArgument);
  EXPECT_NE(r.status().message().find("token"), std::string::npos);
  DriveSession empty;
  EXPECT_FALSE(Server::Start(empty, ServerOptions{}).ok());
}

TEST(ServerStart, APortInUseIsAnIoError) {
  Result<Telemetry> start = PresetTelemetry("downtown");
  VirtualVehicle v(*start);
  Agent agent(MakeLocalModules(), &v, nullptr);
  DriveSession s;
  s.agent = &agent;
  s.vehicle = &v;
  ServerOptions o;
  o.port = 0;
  Result<std::unique_ptr<Server>> first = Server::Start(s, o);
  ASSERT_TRUE(first.ok());
  o.port = (*first)->port();
  Result<std::unique_ptr<Server>> second = Server::Start(s, o);
  ASSERT_FALSE(second.ok());
  EXPECT_EQ(second.status().code(), Status::Code::kIOError);
}

TEST_F(ServerTest, MemoryAuditListsTheDriversDecisions) {
  std::filesystem::path dir =
      std::filesystem::temp_directory_path() / ("scadas_server_test_" + std::to_string(::getpid()));
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  SceneMemoryOptions mo;
  Result<std::unique_ptr<SceneMemory>> memory = SceneMemory::Open(mo, (dir / "memory.db").string());
  ASSERT_TRUE(memory.ok()) << memory.status().ToString();
  StartServer({}, memory->get());
  ASSERT_EQ(Post("/api/turn", json{{"utterance", kAsk}}.dump()).status, 200);
  ASSERT_EQ(Post("/api/confirm", "").status, 200);
  HttpResult a = Get("/api/memory/audit?weather=clear&decided=1");
  ASSERT_EQ(a.status, 200) << a.body;
  json j = a.Json();
  ASSERT_EQ(j["count"], 1) << a.body;
  EXPECT_EQ(j["entries"][0]["decision"], "accepted");
  EXPECT_TRUE(j["entries"][0]["executed"].get<bool>());
  ExpectErrorShape(Get("/api/memory/audit?weather=hail"), 400, "invalid_request_error");
  ExpectErrorShape(Get("/api/memory/audit?limit=abc"), 400, "invalid_request_error");
  EXPECT_EQ(Get("/api/memory/audit?weather=fog").Json()["count"], 0);
  server_.reset();
  agent_.reset();
  memory->reset();
  std::filesystem::remove_all(dir);
}

// The real command: `scadas serve --no-sim --port 0` prints its URL, answers,
// and stops cleanly on SIGTERM.
struct Child {
  pid_t pid = -1;
  FILE* out = nullptr;
};

Child Spawn(const std::vector<std::string>& args) {
  int fds[2];
  if (pipe(fds) != 0) return {};
  pid_t pid = fork();
  if (pid == 0) {
    dup2(fds[1], STDOUT_FILENO);
    close(fds[0]);
    close(fds[1]);
    std::vector<char*> argv;
    for (const auto& a : args) argv.push_back(const_cast<char*>(a.c_str()));
    argv.push_back(nullptr);
    execv(argv[0], argv.data());
    _exit(127);
  }
  close(fds[1]);
  return {pid, fdopen(fds[0], "r")};
}

int WaitExit(pid_t pid) {
  int status = 0;
  waitpid(pid, &status, 0);
  return WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
}

TEST(ServeCommand, PrintsItsUrlAnswersAndStopsOnSigterm) {
  Child c = Spawn({SCADAS_BINARY, "serve", "--no-sim", "--no-memory", "--port", "0"});
  ASSERT_GT(c.pid, 0);
  char line[512] = {0};
  ASSERT_NE(fgets(line, sizeof line, c.out), nullptr);
  std::string s(line);
  const std::string prefix = "scadas serve: listening on http://127.0.0.1:";
  ASSERT_EQ(s.rfind(prefix, 0), 0u) << s;
  int port = std::stoi(s.substr(prefix.size()));
  HttpResult state = Http(port, http::verb::get, "/api/state");
  EXPECT_EQ(state.status, 200) << state.body;
  EXPECT_EQ(state.Json()["info"]["mode"], "virtual");
  HttpResult turn = Http(port, http::verb::post, "/api/turn", json{{"utterance", kAsk}}.dump());
  EXPECT_EQ(turn.status, 200);
  EXPECT_TRUE(turn.Json()["proposal"].is_object()) << turn.body;
  kill(c.pid, SIGTERM);
  EXPECT_EQ(WaitExit(c.pid), 0);
  fclose(c.out);
}

// The load test a user can rerun: one JSON line with the figures, exit 0
// when every reply came back.
TEST(ServeCommand, BenchPrintsTheLoadFiguresAsJson) {
  Child c = Spawn({SCADAS_BINARY, "serve", "bench", "--clients", "3", "--seconds", "1", "--json"});
  ASSERT_GT(c.pid, 0);
  char line[4096] = {0};
  ASSERT_NE(fgets(line, sizeof line, c.out), nullptr);
  json j = json::parse(line, nullptr, false);
  ASSERT_TRUE(j.is_object()) << line;
  EXPECT_EQ(j["clients"], 3);
  EXPECT_GT(j["turns"].get<long>(), 3);
  EXPECT_EQ(j["errors"], 0) << line;
  EXPECT_EQ(j["dropped"], 0);
  EXPECT_GT(j["p99_ms"].get<double>(), 0);
  EXPECT_TRUE(j["memory"].get<bool>());  // a scratch one, never the user's
  EXPECT_EQ(WaitExit(c.pid), 0);
  fclose(c.out);
}

TEST(ServeCommand, RefusesAPublicAddressWithoutAToken) {
  Child c = Spawn(
      {SCADAS_BINARY, "serve", "--no-sim", "--no-memory", "--port", "0", "--host", "0.0.0.0"});
  ASSERT_GT(c.pid, 0);
  EXPECT_EQ(WaitExit(c.pid), 2);
  fclose(c.out);
}

}  // namespace
