// Section 3 of the report: latency per module (local backend), and the
// paper's sequential chain against this pipeline on a model with fixed delays.
#include <map>

#include "eval_context.hpp"
#include "fake_model.hpp"
#include "scadas/agent.hpp"
#include "scadas/camera_renderer.hpp"
#include "scadas/llm_backend.hpp"
#include "scadas/llm_client.hpp"
#include "scadas/local_scene_analyzer.hpp"
#include "scadas/scene_memory.hpp"
#include "scadas/vehicle.hpp"

namespace scadas::eval {

void LocalLatency(Ctx& c) {
  c.md << "## 3. Latency per module\n\n### Local backend, by service type\n\n"
       << "Mean wall time per module (ms) measured in the turns' traces on this machine, local "
          "backend with the local vision module on rendered frames, no scene memory.\n\n";
  const int reps = c.o.quick ? 2 : 10;
  std::unique_ptr<SceneAnalyzer> vision = MakeLocalSceneAnalyzer();
  std::map<std::string, std::map<std::string, std::vector<double>>> ms;  // service -> module
  std::map<std::string, int> turns_of;
  for (int r = 0; r < reps; ++r) {
    Result<SyntheticFrame> f = SyntheticScenarioFrame(r % 2 ? "downtown" : "highway",
                                                      Weather::kUnknown, false, r);
    if (!f.ok()) continue;
    Result<RenderedFrame> frame = RenderCameraFrame(f->view);
    if (!frame.ok()) continue;
    VirtualVehicle vehicle(f->ego);
    Agent agent(MakeLocalModules(), &vehicle, vision.get());
    const std::pair<const char*, bool> script[] = {
        {"could you recommend a safe speed for this road", true},
        {"what is my set speed", false},
        {"set the speed to 30", false},
        {"yes", false},
        {"what's the weather like ahead", true},
    };
    for (const auto& [utterance, with_frame] : script) {
      TurnInput in{utterance, std::nullopt, std::nullopt};
      if (with_frame) in.frame = frame->jpeg;
      TurnTrace t = agent.RunTurn(in);
      ++turns_of[t.service];
      for (const char* m : {"refiner", "vision", "actuator", "responder"}) {
        auto it = t.modules.find(m);
        ms[t.service][m].push_back(it == t.modules.end() ? 0 : it->second.ms);
      }
    }
    c.progress->Show("latency: local run " + std::to_string(r + 1));
  }
  c.progress->Step("latency: local backend");
  std::ofstream csv = c.Csv("latency_local.csv");
  std::ofstream dat(c.out / "latency_local.dat");
  csv << "service,turns,refiner_ms,vision_ms,actuator_ms,responder_ms,total_ms\n";
  c.md << "| service | turns | refiner | vision | actuator | responder | total |\n"
       << "|---|---|---|---|---|---|---|\n";
  for (const char* service : {"conversational", "conversational_adas", "scene_aware"}) {
    if (!ms.count(service)) continue;
    double total = 0;
    std::vector<double> means;
    for (const char* m : {"refiner", "vision", "actuator", "responder"}) {
      means.push_back(Mean(ms[service][m]));
      total += means.back();
    }
    csv << service << "," << turns_of[service];
    dat << service;
    c.md << "| " << service << " | " << turns_of[service];
    for (double v : means) {
      csv << "," << Fixed(v, 3);
      dat << " " << Fixed(v, 3);
      c.md << " | " << Fixed(v, 2);
    }
    csv << "," << Fixed(total, 3) << "\n";
    dat << "\n";
    c.md << " | " << Fixed(total, 2) << " |\n";
  }
  dat.close();
  c.md << "\nThe paper measured its GPT-4o chain at seconds per module (vision 8-17 s); the "
          "local backend answers in milliseconds, the vision module dominating.\n\n";
  c.PlotOrNote("latency_local",
               "set title 'Local backend: latency per module by service type'\n"
               "set ylabel 'ms per turn'\nset style data histograms\n"
               "set style histogram rowstacked\nset style fill solid 0.8 border -1\n"
               "set boxwidth 0.6\nset key top left\nset grid ytics\nset yrange [0:*]\n"
               "plot 'latency_local.dat' using 2:xtic(1) title 'refiner', '' using 3 title "
               "'vision', '' using 4 title 'actuator', '' using 5 title 'responder'");
}

void ModelLatency(Ctx& c) {
  double scale = c.o.quick ? 0.05 : 1.0;
  double td = c.o.text_delay_s * scale, vd = c.o.vision_delay_s * scale;
  c.md << "### Against a model with fixed delays: paper's sequential chain vs this pipeline\n\n"
       << "A fake Chat Completions server on loopback (the test double of tests/, a scripted "
          "model, not an LLM) answers every text call after " << Fixed(td, 2)
       << " s and every image call after " << Fixed(vd, 2)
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
  Result<OpenAiBackend> b = MakeOpenAiBackend(FakeBackendOptions(server, HistoryMode::kBounded, vd));
  if (!b.ok()) {
    c.Note("openai backend against the fake server: " + b.status().message());
    return;
  }
  Result<SyntheticFrame> f = SyntheticScenarioFrame("highway", Weather::kFog, false, 0);
  Result<RenderedFrame> frame = f.ok() ? RenderCameraFrame(f->view) : Result<RenderedFrame>(f.status());
  if (!frame.ok()) {
    c.Note("render: " + frame.status().message());
    return;
  }
  Result<std::unique_ptr<SceneMemory>> mem =
      SceneMemory::Open(SceneMemoryOptions{}, (c.scratch.path / "latency.db").string());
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
  struct Step {
    const char* label;
    const char* utterance;
    bool frame;
  };
  const Step script[] = {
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
  for (const Step& s : script) {
    size_t before = server.requests().size();
    TurnInput in{s.utterance, std::nullopt, std::nullopt};
    if (s.frame) in.frame = frame->jpeg;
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
    auto mod = [&](const char* m) {
      auto it = t.modules.find(m);
      return it == t.modules.end() ? 0.0 : it->second.ms;
    };
    csv << "\"" << s.label << "\"," << t.service << "," << calls << "," << vision_calls << ","
        << Fixed(pipe, 3) << "," << Fixed(seq, 3) << "," << Fixed(mod("refiner"), 1) << ","
        << Fixed(mod("vision"), 1) << "," << Fixed(mod("actuator"), 1) << ","
        << Fixed(mod("responder"), 1) << "," << t.scene_source << "\n";
    c.md << "| " << s.label << " | " << t.service << " | " << calls << " | " << Fixed(pipe, 2)
         << " | " << Fixed(seq, 2) << " | "
         << (seq > 0 ? Fixed(100 * (1 - pipe / seq), 0) + " %" : "-") << " | "
         << (t.scene_source.empty() ? "-" : t.scene_source) << " |\n";
    c.progress->Step(std::string("latency vs fake model: ") + s.label);
  }
  c.md << "| **all** | | | **" << Fixed(sum_pipe, 2) << "** | **" << Fixed(sum_seq, 2) << "** | "
       << (sum_seq > 0 ? Fixed(100 * (1 - sum_pipe / sum_seq), 0) + " %" : "-") << " | |\n\n"
       << "Model calls counts what the pipeline sent; a refinement answered from the cache or a "
          "scene answered from memory makes no call, so the sequential chain re-sends only what "
          "the pipeline really sent (the paper's chain would have called every module every "
          "turn, so its real cost is higher than this column).\n\n";
}

}  // namespace scadas::eval
