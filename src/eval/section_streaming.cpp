// Section 7 of the report: time to the first spoken word, streamed against
// whole replies, against a model at the paper's pace (first token after
// 0.5 s, then 30 tokens/s), beside the paper's latency.
#include <map>

#include "eval_context.hpp"
#include "fake_model.hpp"
#include "scadas/agent/agent.hpp"
#include "scadas/backends/openai/llm_backend.hpp"
#include "scadas/model_server/chat_test_server.hpp"
#include "scadas/model_server/server_variants.hpp"
#include "scadas/sim/virtual_vehicle.hpp"
#include "session_runner.hpp"

namespace scadas::eval {
namespace {

// The paper reports about 3 s for a conversational turn on GPT-4o.
constexpr double kPaperConversationalS = 3.0;

struct Mode {
  const char* label;
  bool stream;
  OpenAiBackendOptions::RefinerUse refiner;
};

struct Case {
  const char* label;
  const char* plot_label;  // short, for the x axis
  const char* utterance;
  bool frame;  // scene-aware: the camera frame goes to vision
};

}  // namespace

void Streaming(Ctx& c) {
  const double scale = c.o.quick ? 0.05 : 1.0;
  testing::Pace pace{0.5 * scale, 30 / scale};
  const int reps = c.o.quick ? 1 : 3;
  c.md << "## 7. Time to the first spoken word\n\n"
       << "The openai backend against a model on loopback at the paper's pace: the first token "
          "after 0.5 s, then 30 tokens/s (a streamed reply arrives a token a chunk; a whole reply "
          "when its last token would have). The time from the start of the turn to the first "
          "sentence passed on to the driver (TurnTrace `first_sentence_ms`: streamed, as soon "
          "as the guard cleared it; whole, when the turn ends), median of "
       << reps << " runs each. The paper reports about " << Fixed(kPaperConversationalS, 0)
       << " s for a conversational turn. `--refiner-model when-unsure` (the default of the "
          "command line, so its streamed row is what `chat` and `serve` do) asks the model to read "
          "the request only when the local grammar is not sure of it.\n\n";
  if (c.o.quick) c.Note("--quick: the model's pace scaled 20x faster.");
  std::optional<RenderedScenario> shot = RenderScenario(c, "highway", Weather::kFog);
  // The paper's chain first, then each change on its own, then both (the default).
  const Mode modes[] = {
      {"whole, refiner always (the paper's chain)", false,
       OpenAiBackendOptions::RefinerUse::kAlways},
      {"streamed, refiner always", true, OpenAiBackendOptions::RefinerUse::kAlways},
      {"whole, refiner when unsure", false, OpenAiBackendOptions::RefinerUse::kWhenGrammarUnsure},
      {"streamed, refiner when unsure (the default)", true,
       OpenAiBackendOptions::RefinerUse::kWhenGrammarUnsure},
  };
  const Case cases[] = {
      {"conversational", "conversational", "what is my set speed", false},
      {"conversational ADAS (recommendation)", "recommendation",
       "could you recommend a safe speed for this road", false},
      {"scene-aware (camera)", "scene-aware (camera)", "what's a safe speed in this fog", true},
  };
  std::ofstream csv = c.Csv("first_word.csv");
  csv << "mode,turn,first_sentence_s,turn_s,model_calls\n";
  c.md
      << "| turn | mode | first word (s) | whole turn (s) | model calls |\n|---|---|---|---|---|\n";
  std::ofstream dat(c.out / "first_word.dat");
  dat << "# case whole streamed whole_unsure streamed_unsure paper\n";
  std::map<std::string, std::map<std::string, double>> medians;
  for (const Case& k : cases) {
    if (k.frame && !shot) continue;
    for (const Mode& m : modes) {
      std::vector<double> first, whole;
      int calls = 0;
      for (int rep = 0; rep < reps; ++rep) {
        auto model = std::make_shared<testing::ScriptedChatModel>();
        testing::ChatTestServer server(testing::PacedHandler(model, pace));
        OpenAiBackendOptions o = FakeBackendOptions(server, HistoryMode::kBounded, 5);
        o.config.stream = m.stream;
        o.refiner_use = m.refiner;
        o.turn_deadline_s = OpenAiBackendOptions{}.turn_deadline_s;  // the command line's
        Result<OpenAiBackend> b = MakeOpenAiBackend(o);
        if (!b.ok()) {
          c.Note("first word: " + b.status().message());
          return;
        }
        Telemetry start = shot ? shot->scene.ego : Telemetry{};
        VirtualVehicle vehicle(start);
        Agent agent(std::move(b->modules), &vehicle, b->vision.get());
        TurnInput in{k.utterance, std::nullopt, std::nullopt};
        if (k.frame) {
          in.frame = shot->frame.jpeg;
        } else if (shot) {
          in.scene = shot->frame.facts;
        }
        in.on_sentence = [](const std::string&) {};
        auto t0 = Clock::now();
        TurnTrace t = agent.RunTurn(in);
        whole.push_back(SecondsSince(t0));
        first.push_back(t.first_sentence_ms.value_or(whole.back() * 1000) / 1000);
        calls = t.llm_calls();
      }
      double f = Median(first), w = Median(whole);
      medians[k.label][m.label] = f;
      csv << "\"" << m.label << "\",\"" << k.label << "\"," << Fixed(f, 3) << "," << Fixed(w, 3)
          << "," << calls << "\n";
      c.md << "| " << k.label << " | " << m.label << " | " << Fixed(f, 2) << " | " << Fixed(w, 2)
           << " | " << calls << " |\n";
    }
    c.progress->Step(std::string("first word: ") + k.label);
  }
  c.md << "\n";
  int row = 0;
  for (const Case& k : cases) {
    auto it = medians.find(k.label);
    if (it == medians.end()) continue;
    dat << row++ << " \"" << k.plot_label << "\"";
    for (const Mode& m : modes) dat << " " << Fixed(it->second[m.label], 3);
    dat << " " << (row == 1 ? Fixed(kPaperConversationalS, 1) : "0") << "\n";
  }
  dat.close();
  c.Wrote((c.out / "first_word.dat").string());
  c.PlotOrNote(
      "first_word",
      "set title 'Time to the first spoken word (model at 0.5 s + 30 tokens/s)'\n"
      "set style data histograms\nset style histogram clustered gap 1\n"
      "set style fill solid 0.85 border -1\nset ylabel 'seconds'\nset grid ytics\n"
      "set key outside below horizontal maxrows 3 font ',9'\nset yrange [0:*]\n"
      "set xtics nomirror\n"
      "plot 'first_word.dat' using 3:xtic(2) title 'whole, refiner always (paper chain)', "
      "'' using 4 title 'streamed, refiner always', '' using 5 title 'whole, refiner when unsure', "
      "'' using 6 title 'streamed, refiner when unsure (default)', "
      "'' using 7 title 'paper (conversational)'");
}

}  // namespace scadas::eval
