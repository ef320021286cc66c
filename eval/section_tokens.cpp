// Section 4 of the report: input and output tokens per module over a
// 23-invocation session, bounded against unbounded history.
#include <map>

#include "eval_context.hpp"
#include "fake_model.hpp"
#include "scadas/agent.hpp"
#include "scadas/camera_renderer.hpp"
#include "scadas/llm_backend.hpp"
#include "scadas/vehicle.hpp"

namespace scadas::eval {

void Tokens(Ctx& c) {
  const int kInvocations = 23;
  c.md << "## 4. Tokens per module over a " << kInvocations << "-invocation session\n\n"
       << "The openai backend against the fake model server (no delay), which reports usage "
          "counted with scadas::TokenCounter on the requests it received (prompt) and the "
          "replies it sent (completion). The same scripted " << kInvocations
       << "-turn drive with bounded history (the prompt builder's budget) and unbounded "
          "history (every earlier turn verbatim, the paper's way).\n\n";
  Result<SyntheticFrame> f = SyntheticScenarioFrame("highway", Weather::kRain, false, 0);
  Result<RenderedFrame> frame = f.ok() ? RenderCameraFrame(f->view) : Result<RenderedFrame>(f.status());
  if (!frame.ok()) {
    c.Note("render: " + frame.status().message());
    return;
  }
  const std::pair<const char*, bool> script[] = {
      {"could you recommend a safe speed for this road", true},
      {"yes", false},
      {"what is my set speed", false},
      {"keep more distance from the car ahead", false},
      {"yes", false},
      {"what's the road like ahead", true},
      {"could you recommend a safe speed for this road", true},
      {"make it 5 slower", false},
  };
  const char* modules[] = {"refiner", "vision", "actuator", "responder"};
  std::map<std::string, std::vector<std::map<std::string, ModuleTiming>>> runs;
  for (HistoryMode mode : {HistoryMode::kBounded, HistoryMode::kUnbounded}) {
    std::string name = mode == HistoryMode::kBounded ? "bounded" : "unbounded";
    FakeModel fake;
    testing::ChatTestServer server(std::ref(fake));
    Result<OpenAiBackend> b = MakeOpenAiBackend(FakeBackendOptions(server, mode, 1));
    if (!b.ok()) {
      c.Note("openai backend against the fake server: " + b.status().message());
      return;
    }
    VirtualVehicle vehicle(f->ego);
    Agent agent(std::move(b->modules), &vehicle, b->vision.get());
    for (int i = 0; i < kInvocations; ++i) {
      const auto& [utterance, with_frame] = script[i % std::size(script)];
      TurnInput in{utterance, std::nullopt, std::nullopt};
      if (with_frame) in.frame = frame->jpeg;
      runs[name].push_back(agent.RunTurn(in).modules);
    }
    c.progress->Step("tokens: " + name + " history");
  }
  std::ofstream csv = c.Csv("tokens.csv");
  std::ofstream dat(c.out / "tokens.dat");
  csv << "history,invocation,module,tokens_in,tokens_out\n";
  dat << "# invocation bounded_in unbounded_in bounded_out unbounded_out responder_b responder_u\n";
  std::map<std::string, std::map<std::string, std::pair<long, long>>> totals;
  for (int i = 0; i < kInvocations; ++i) {
    long in_b = 0, in_u = 0, out_b = 0, out_u = 0;
    for (const auto& [name, turns] : runs) {
      for (const char* m : modules) {
        auto it = turns[i].find(m);
        if (it == turns[i].end()) continue;
        csv << name << "," << i + 1 << "," << m << "," << it->second.tokens_in << ","
            << it->second.tokens_out << "\n";
        totals[name][m].first += it->second.tokens_in;
        totals[name][m].second += it->second.tokens_out;
        (name == "bounded" ? in_b : in_u) += it->second.tokens_in;
        (name == "bounded" ? out_b : out_u) += it->second.tokens_out;
      }
    }
    auto resp = [&](const std::string& name) {
      auto it = runs[name][i].find("responder");
      return it == runs[name][i].end() ? 0 : it->second.tokens_in;
    };
    dat << i + 1 << " " << in_b << " " << in_u << " " << out_b << " " << out_u << " "
        << resp("bounded") << " " << resp("unbounded") << "\n";
  }
  dat.close();
  c.md << "| module | input, bounded | input, unbounded | output, bounded | output, unbounded |\n"
       << "|---|---|---|---|---|\n";
  long tb = 0, tu = 0;
  for (const char* m : modules) {
    auto b = totals["bounded"][m], u = totals["unbounded"][m];
    tb += b.first;
    tu += u.first;
    c.md << "| " << m << " | " << b.first << " | " << u.first << " | " << b.second << " | "
         << u.second << " |\n";
  }
  c.md << "| **all** | **" << tb << "** | **" << tu << "** | | |\n\n";
  auto last_in = [&](const std::string& name, int i) {
    long s = 0;
    for (const auto& [m, t] : runs[name][i]) s += t.tokens_in;
    return s;
  };
  if (!runs["bounded"].empty()) {
    c.md << "Input tokens of the first and last invocation: bounded " << last_in("bounded", 0)
         << " -> " << last_in("bounded", kInvocations - 1) << ", unbounded "
         << last_in("unbounded", 0) << " -> " << last_in("unbounded", kInvocations - 1)
         << ".\n\n";
  }
  c.PlotOrNote("tokens_input",
               "set title 'Input tokens per invocation (all modules)'\n"
               "set xlabel 'invocation'\nset ylabel 'tokens'\nset key top left\nset grid\n"
               "set yrange [0:*]\n"
               "plot 'tokens.dat' using 1:2 with linespoints lw 2 title 'bounded history', "
               "'' using 1:3 with linespoints lw 2 title 'unbounded history', "
               "'' using 1:6 with lines dt 2 title 'responder, bounded', "
               "'' using 1:7 with lines dt 2 title 'responder, unbounded'");
  c.PlotOrNote("tokens_output",
               "set title 'Output tokens per invocation (all modules)'\n"
               "set xlabel 'invocation'\nset ylabel 'tokens'\nset key top left\nset grid\n"
               "set yrange [0:*]\n"
               "plot 'tokens.dat' using 1:4 with linespoints lw 2 title 'bounded history', "
               "'' using 1:5 with linespoints lw 2 title 'unbounded history'");
}

}  // namespace scadas::eval
