// Section 3 of the report, second half: the paper's sequential chain against
// this project's pipeline, both on the fake model with fixed delays, as a
// table and as a bar plot (latency_model.png).
#include <optional>

#include "eval_context.hpp"
#include "fake_model.hpp"
#include "scadas/agent/agent.hpp"
#include "scadas/backends/openai/llm_backend.hpp"
#include "scadas/backends/openai/llm_client.hpp"
#include "scadas/core/vehicle.hpp"
#include "scadas/memory/scene_memory.hpp"
#include "scadas/sim/camera_renderer.hpp"
#include "scadas/sim/virtual_vehicle.hpp"
#include "session_runner.hpp"

namespace scadas::eval {
namespace {

// What one scripted turn cost.
struct StepTiming {
  double pipeline_s = 0;
  double sequential_s = 0;
  int calls = 0;
  int vision_calls = 0;
  bool frame = false;  // the turn came with a camera frame
};

// The scripted turns, in order.
enum Step { kFirstVisit, kConfirm, kSamePlaceAgain, kConversational, kSteps };

// One bar of latency_model.png. A bar whose timing is missing leaves its slot
// on the plot, labelled with `pending`.
struct LatencyBar {
  std::string label;  // "\\n" breaks the tick label
  std::optional<double> seconds;
  unsigned rgb;
  std::string pending;
};

// The plot's bars. The third is the scene-aware revisit answered from scene
// memory without a vision call (the agent's remembered views); when the
// same-place turn did call vision (the view did not match) its slot says so.
std::vector<LatencyBar> Bars(const std::vector<StepTiming>& t) {
  std::vector<LatencyBar> bars = {
      {"paper-style sequential chain\\n(scene-aware, first visit)", t[kFirstVisit].sequential_s,
       0xcc6677, ""},
      {"this pipeline\\n(scene-aware, first visit)", t[kFirstVisit].pipeline_s, 0x4477aa, ""},
      {"revisit with memory hit\\n(scene-aware, same place again)", std::nullopt, 0x228833,
       "no memory hit:\\nthe revisit's view did not\\nmatch, vision was called"},
  };
  const StepTiming& again = t[kSamePlaceAgain];
  if (again.frame && again.vision_calls == 0) bars[2].seconds = again.pipeline_s;
  return bars;
}

void PlotBars(Ctx& c, const std::vector<LatencyBar>& bars, double td, double vd) {
  std::ofstream dat(c.out / "latency_model.dat");
  dat << "# label seconds colour ('?': not measured)\n";
  std::string labels;
  for (size_t i = 0; i < bars.size(); ++i) {
    const LatencyBar& b = bars[i];
    dat << '"' << b.label << "\" " << (b.seconds ? Fixed(*b.seconds, 3) : std::string("?")) << " "
        << b.rgb << "\n";
    if (!b.seconds) {
      // An empty dashed box where the bar will stand, and why it is empty.
      std::string x0 = Fixed(i - 0.3, 1), x1 = Fixed(i + 0.3, 1);
      labels += "set object " + std::to_string(i + 1) + " rect from " + x0 + ", graph 0 to " + x1 +
                ", graph 0.3 fillstyle empty border lc rgb " + std::to_string(b.rgb) +
                " dashtype 2 lw 2\n" + "set label " + std::to_string(i + 1) + " \"" + b.pending +
                "\" at " + std::to_string(i) + ", graph 0.42 center front\n";
    }
  }
  dat.close();
  c.PlotOrNote("latency_model",
               "set title 'Scene-aware turn against a model answering text in " + Fixed(td, 2) +
                   " s and images in " + Fixed(vd, 2) +
                   " s'\nset ylabel 'seconds (wall time of the turn)'\nset bmargin 4\n"
                   "set style fill solid 0.85 border -1\nset boxwidth 0.6\n"
                   "set xrange [-0.6:" +
                   std::to_string(bars.size()) +
                   "-0.4]\n"
                   "set yrange [0:*]\nset grid ytics\nset key off\nset datafile missing '?'\n" +
                   labels +
                   "plot 'latency_model.dat' using 0:2:(0.6):3:xtic(1) with boxes lc rgb variable, "
                   "'' using 0:2:(sprintf('%.2f s', $2)) with labels offset 0,0.8");
}

}  // namespace

void ModelLatency(Ctx& c) {
  double scale = c.o.quick ? 0.05 : 1.0;
  double td = c.o.text_delay_s * scale, vd = c.o.vision_delay_s * scale;
  c.md << "### Against a model with fixed delays: paper's sequential chain vs this pipeline\n\n"
       << "A fake Chat Completions server on loopback (the test double of tests/, a scripted "
          "model, not an LLM) answers every text call after "
       << Fixed(td, 2) << " s and every image call after " << Fixed(vd, 2)
       << " s. \"Pipeline\" is the agent's measured wall time for the turn (refiner and vision "
          "in flight together, refinements cached, scene memory on). \"Sequential chain\" "
          "sends the very requests that turn made one after another, as the paper's chain did, "
          "and measures that.\n\n";
  if (c.o.quick) c.Note("--quick: model delays scaled down 20x.");
  FakeModelOptions fo;
  fo.text_delay_s = td;
  fo.vision_delay_s = vd;
  FakeModel fake(fo);
  testing::ChatTestServer server(std::ref(fake));
  Result<OpenAiBackend> b =
      MakeOpenAiBackend(FakeBackendOptions(server, HistoryMode::kBounded, vd));
  if (!b.ok()) {
    c.Note("openai backend against the fake server: " + b.status().message());
    return;
  }
  std::optional<RenderedScenario> shot = RenderScenario(c, "highway", Weather::kFog);
  if (!shot) return;
  const SyntheticFrame* f = &shot->scene;
  const RenderedFrame* frame = &shot->frame;
  // The same view on a later lap: the renderer's random parts redrawn.
  CameraView later_view = f->view;
  later_view.seed = 777;
  Result<RenderedFrame> later = RenderCameraFrame(later_view);
  if (!later.ok()) {
    c.Note("render: " + later.status().message());
    return;
  }
  Result<std::unique_ptr<SceneMemory>> mem = FreshSessionMemory(c.scratch.path, "latency");
  VirtualVehicle vehicle(f->ego);
  AgentOptions ao;
  ao.memory = mem.ok() ? mem->get() : nullptr;
  Agent agent(std::move(b->modules), &vehicle, b->vision.get(), ao);
  LlmConfig direct;
  direct.base_url = server.base_url();
  direct.api_key = "test-double";
  direct.max_retries = 0;
  direct.timeout_ms = static_cast<long>(vd * 1000 * 3 + 5000);
  std::unique_ptr<LlmClient> client = MakeHttpLlmClient(direct);
  struct ScriptedTurn {
    const char* label;
    const char* utterance;
    bool frame;
  };
  // In the order of the Step enum.
  const ScriptedTurn script[kSteps] = {
      {"scene-aware, first visit", "could you recommend a safe speed for this road", true},
      {"confirm (actuation)", "yes", false},
      {"scene-aware, same place again", "could you recommend a safe speed for this road", true},
      {"conversational", "what is my set speed", false},
  };
  std::ofstream csv = c.Csv("latency_model.csv");
  csv << "turn,service,model_calls,vision_calls,pipeline_s,sequential_s,refiner_ms,vision_ms,"
         "actuator_ms,responder_ms,scene_source\n";
  c.md << "| turn | service | model calls | pipeline (s) | sequential chain (s) | saved | scene "
          "from |\n|---|---|---|---|---|---|---|\n";
  double sum_pipe = 0, sum_seq = 0;
  std::vector<StepTiming> timings;
  for (const ScriptedTurn& s : script) {
    size_t before = server.requests().size();
    TurnInput in{s.utterance, std::nullopt, std::nullopt};
    if (s.frame) in.frame = frame->jpeg;
    if (&s == &script[kSamePlaceAgain]) {
      // Around the loop and back to the first visit's spot, seeing it again.
      (void)vehicle.Override(
          {{"edge", f->ego.edge}, {"lane", f->ego.lane}, {"pos_m", f->ego.pos_m}});
      in.frame = later->jpeg;
    }
    auto t0 = Clock::now();
    TurnTrace t = agent.RunTurn(in);
    double pipe = SecondsSince(t0);
    std::vector<testing::ReceivedRequest> reqs = server.requests();
    int vision_calls = 0;
    auto s0 = Clock::now();
    for (size_t i = before; i < reqs.size(); ++i) {
      nlohmann::json body = reqs[i].Json();
      ChatRequest r;
      r.module = testing::ModuleOf(body);
      if (r.module == "vision") ++vision_calls;
      r.messages = body["messages"];
      if (body.contains("tools")) r.tools = body["tools"];
      if (body.contains("tool_choice")) r.tool_choice = body["tool_choice"];
      if (body.contains("response_format")) r.response_format = body["response_format"];
      r.max_tokens = body.value("max_tokens", 300);
      (void)client->Complete(r);
    }
    double seq = SecondsSince(s0);
    int calls = static_cast<int>(reqs.size() - before);
    sum_pipe += pipe;
    sum_seq += seq;
    timings.push_back({pipe, seq, calls, vision_calls, s.frame});
    auto mod = [&](const char* m) {
      auto it = t.modules.find(m);
      return it == t.modules.end() ? 0.0 : it->second.ms;
    };
    csv << "\"" << s.label << "\"," << t.service << "," << calls << "," << vision_calls << ","
        << Fixed(pipe, 3) << "," << Fixed(seq, 3) << "," << Fixed(mod("refiner"), 1) << ","
        << Fixed(mod("vision"), 1) << "," << Fixed(mod("actuator"), 1) << ","
        << Fixed(mod("responder"), 1) << "," << (t.scene_read ? t.scene_source : "") << "\n";
    c.md << "| " << s.label << " | " << t.service << " | " << calls << " | " << Fixed(pipe, 2)
         << " | " << Fixed(seq, 2) << " | "
         << (seq > 0 ? Fixed(100 * (1 - pipe / seq), 0) + " %" : "-") << " | "
         << (t.scene_read ? t.scene_source : "-") << " |\n";
    c.progress->Step(std::string("latency vs fake model: ") + s.label);
  }
  c.md << "| **all** | | | **" << Fixed(sum_pipe, 2) << "** | **" << Fixed(sum_seq, 2) << "** | "
       << (sum_seq > 0 ? Fixed(100 * (1 - sum_pipe / sum_seq), 0) + " %" : "-") << " | |\n\n"
       << "Model calls counts what the pipeline sent; a refinement answered from the cache or a "
          "scene answered from memory makes no call, so the sequential chain re-sends only what "
          "the pipeline really sent (the paper's chain would have called every module every "
          "turn, so its real cost is higher than this column).\n\n";
  std::vector<LatencyBar> bars = Bars(timings);
  PlotBars(c, bars, td, vd);
  c.md << "The plot: the scene-aware turn on a first visit, the paper's way and ours, and a "
          "revisit answered from scene memory"
       << (bars[2].seconds
               ? " (" + Fixed(*bars[2].seconds, 2) + " s: the same-place turn made no vision call)."
               : ", a slot left empty: the revisit's frame did not match the stored view, so "
                 "vision was called.")
       << (bars[2].seconds && bars[0].seconds && *bars[0].seconds > 0
               ? " The revisit takes " + Fixed(*bars[2].seconds / *bars[0].seconds, 2) +
                     " of the paper-style chain's time for the same question."
               : std::string())
       << " The paper measured GPT-4o's vision at 8-17 s a call; the fake model's " << Fixed(vd, 2)
       << " s is " << (c.o.quick ? "that low end scaled down" : "its low end") << ".\n\n";
}

}  // namespace scadas::eval
