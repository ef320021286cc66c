// Section 4 of the report: input and output tokens per module over a
// 23-invocation session, bounded against unbounded history.
#include <algorithm>
#include <map>

#include "eval_context.hpp"
#include "fake_model.hpp"
#include "scadas/agent/agent.hpp"
#include "scadas/backends/openai/llm_backend.hpp"
#include "scadas/core/vehicle.hpp"
#include "scadas/sim/camera_renderer.hpp"
#include "scadas/sim/virtual_vehicle.hpp"

namespace scadas::eval {
namespace {

// Two panels side by side, bounded and unbounded history, each a stacked bar
// a invocation with one segment a module (like the paper's token figure), on
// one y scale. `first_column` is tokens.dat's column of the bounded refiner.
void PlotPerModule(Ctx& c, const std::string& name, const std::string& title, int first_column,
                   long tallest) {
  auto panel = [&](const std::string& heading, int col) {
    std::string plot = "set title '" + heading + "'\nplot 'tokens.dat' using " +
                       std::to_string(col) +
                       ":xtic(int($1) % 5 == 0 || $1 == 1 ? stringcolumn(1) : '') title "
                       "'refiner'";
    const char* others[] = {"vision", "actuator", "responder"};
    for (int k = 0; k < 3; ++k) {
      plot += ", '' using " + std::to_string(col + 1 + k) + " title '" + others[k] + "'";
    }
    return plot + "\n";
  };
  c.PlotOrNote(name,
               "set multiplot layout 1,2 title '" + title +
                   "'\n"
                   "set style data histograms\nset style histogram rowstacked\n"
                   "set style fill solid 0.85 border -1\nset boxwidth 0.8\n"
                   "set xlabel 'invocation'\nset ylabel 'tokens'\nset grid ytics\n"
                   "set key top left\nset yrange [0:" +
                   std::to_string(tallest * 115 / 100 + 1) + "]\n" +
                   panel("bounded history (this project)", first_column) +
                   panel("unbounded history (as the paper sent it)", first_column + 4) +
                   "unset multiplot",
               1200, 540);
}

}  // namespace

void Tokens(Ctx& c) {
  const int kInvocations = 23;
  c.md << "## 4. Tokens per module over a " << kInvocations << "-invocation session\n\n"
       << "The openai backend against the fake model server (no delay), which reports usage "
          "counted with scadas::TokenCounter on the requests it received (prompt) and the "
          "replies it sent (completion). The same scripted "
       << kInvocations
       << "-turn drive with bounded history (the prompt builder's budget) and unbounded "
          "history (every earlier turn verbatim, the paper's way).\n\n";
  std::optional<RenderedScenario> shot = RenderScenario(c, "highway", Weather::kRain);
  if (!shot) return;
  const SyntheticFrame* f = &shot->scene;
  const RenderedFrame* frame = &shot->frame;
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
  // Columns 2-5 input bounded, 6-9 input unbounded, 10-13 output bounded,
  // 14-17 output unbounded; modules in the order of `modules`.
  dat << "# invocation, then input (bounded, unbounded) and output (bounded, unbounded) per "
         "module: refiner vision actuator responder\n";
  std::map<std::string, std::map<std::string, std::pair<long, long>>> totals;
  long max_in = 0, max_out = 0;  // the tallest stack, so both panels share a scale
  for (int i = 0; i < kInvocations; ++i) {
    dat << i + 1;
    for (bool input : {true, false}) {
      for (const char* name : {"bounded", "unbounded"}) {
        long stack = 0;
        for (const char* m : modules) {
          auto it = runs[name][i].find(m);
          long v = 0;
          if (it != runs[name][i].end()) v = input ? it->second.tokens_in : it->second.tokens_out;
          dat << " " << v;
          stack += v;
        }
        (input ? max_in : max_out) = std::max(input ? max_in : max_out, stack);
      }
    }
    dat << "\n";
    for (const auto& [name, turns] : runs) {
      for (const char* m : modules) {
        auto it = turns[i].find(m);
        if (it == turns[i].end()) continue;
        csv << name << "," << i + 1 << "," << m << "," << it->second.tokens_in << ","
            << it->second.tokens_out << "\n";
        totals[name][m].first += it->second.tokens_in;
        totals[name][m].second += it->second.tokens_out;
      }
    }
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
         << last_in("unbounded", 0) << " -> " << last_in("unbounded", kInvocations - 1) << ".\n\n";
  }
  PlotPerModule(c, "tokens_input", "Input tokens per invocation, by module", 2, max_in);
  PlotPerModule(c, "tokens_output", "Output tokens per invocation, by module", 10, max_out);
}

}  // namespace scadas::eval
