// Section 8 of the report: the turn deadline. Against test servers that
// answer slowly, never, or in nonsense (and a good one at the paper's pace,
// for reference), the time from the end of the driver's words (the turn's
// start) to the first reply sentence passed on, p50 and p99 over 50 turns,
// how many turns carried a line about the model, and when the model was set
// aside.
#include <algorithm>
#include <cmath>

#include "eval_context.hpp"
#include "fake_model.hpp"
#include "scadas/agent/agent.hpp"
#include "scadas/backends/openai/llm_backend.hpp"
#include "scadas/model_server/chat_test_server.hpp"
#include "scadas/model_server/server_variants.hpp"
#include "scadas/sim/virtual_vehicle.hpp"

namespace scadas::eval {
namespace {

// A drive's worth of requests, round and round.
const char* const kWords[] = {"could you recommend a safe speed for this road",
                              "what is my set speed", "set the speed to 30 mph", "yes",
                              "what is the speed limit here"};

bool AboutTheModel(const std::string& sentence) {
  return sentence.find("model") != std::string::npos;
}

struct Row {
  std::string server;
  double p50 = 0, p99 = 0, max = 0;
  int lines = 0;
  int set_aside_at = 0;  // 0: never
  int model_calls = 0;
};

}  // namespace

void Deadline(Ctx& c) {
  const int turns = c.o.quick ? 12 : 50;
  const double deadline_s = c.o.quick ? 0.5 : 2.0;
  c.md << "## 8. The turn deadline\n\n"
       << "The openai backend with `--turn-deadline " << Fixed(deadline_s, 1)
       << "` against `scadas test-server` variants over real HTTP, " << turns
       << " turns each (a recommendation, state questions, a set speed and its confirmation, "
          "round and round): the time from the start of the turn (the end of the driver's "
          "words) to the first reply sentence passed on (TurnTrace `first_sentence_ms`), the "
          "turns that carried a line about the model, the turn the model was set aside at, and "
          "the model calls made. The retries are the command line's (30 s an attempt, 3 "
          "retries): a call the turn stops waiting for is closed, and a retry that does not "
          "fit is not made.\n\n";
  if (c.o.quick) c.Note("--quick: a 0.5 s deadline and 12 turns.");
  struct Server {
    const char* label;
    std::optional<testing::ServerVariant> variant;  // null: the full server at the paper's pace
  };
  const Server servers[] = {
      {"good, at the paper's pace", std::nullopt},
      {"slow (answers after 5 s)", testing::ServerVariant::kSlow},
      {"never answers", testing::ServerVariant::kNever},
      {"nonsense", testing::ServerVariant::kNonsense},
  };
  std::ofstream csv = c.Csv("deadline.csv");
  csv << "server,turn,first_sentence_s,model_line,standing\n";
  std::vector<Row> rows;
  for (const Server& s : servers) {
    auto model = std::make_shared<testing::ScriptedChatModel>();
    testing::ChatTestServer server(s.variant ? testing::VariantHandler(*s.variant, model)
                                             : testing::PacedHandler(model, testing::Pace{}));
    OpenAiBackendOptions o = FakeBackendOptions(server, HistoryMode::kBounded, 6);
    o.turn_deadline_s = deadline_s;
    o.config.timeout_ms = 30000;
    o.config.max_retries = 3;
    o.refiner_use = OpenAiBackendOptions::RefinerUse::kWhenGrammarUnsure;
    Result<OpenAiBackend> b = MakeOpenAiBackend(o);
    if (!b.ok()) {
      c.Note("deadline: " + b.status().message());
      return;
    }
    Telemetry start;
    start.speed_mph = 40;
    start.set_speed_mph = 40;
    start.speed_limit_mph = 45;
    VirtualVehicle vehicle(start);
    Agent agent(std::move(b->modules), &vehicle, b->vision.get());
    SceneFacts scene;
    scene.weather = Weather::kFog;
    scene.visibility_m = 80;
    Row row;
    row.server = s.label;
    std::vector<double> first;
    for (int i = 0; i < turns; ++i) {
      std::vector<std::string> said;
      TurnInput in{kWords[i % 5], i == 0 ? std::optional<SceneFacts>(scene) : std::nullopt,
                   std::nullopt};
      in.on_sentence = [&said](const std::string& x) { said.push_back(x); };
      auto t0 = Clock::now();
      TurnTrace t = agent.RunTurn(in);
      const double whole = SecondsSince(t0);
      first.push_back(t.first_sentence_ms.value_or(whole * 1000) / 1000);
      const int about = static_cast<int>(std::count_if(said.begin(), said.end(), AboutTheModel));
      row.lines += about > 0;
      row.model_calls += t.llm_calls();
      const bool aside = t.model && t.model->standing == ModelStanding::kSetAside;
      if (t.model && t.model->set_aside_this_turn && row.set_aside_at == 0)
        row.set_aside_at = i + 1;
      csv << "\"" << s.label << "\"," << i + 1 << "," << Fixed(first.back(), 3) << "," << about
          << "," << (aside ? "set_aside" : "in_use") << "\n";
    }
    row.p50 = Percentile(first, 0.5);
    row.p99 = Percentile(first, 0.99);
    row.max = *std::max_element(first.begin(), first.end());
    rows.push_back(row);
    c.progress->Step(std::string("deadline: ") + s.label);
  }
  c.md << "| server | first sentence p50 (s) | p99 (s) | max (s) | turns with a line about the "
          "model | set aside at turn | model calls |\n|---|---:|---:|---:|---:|---:|---:|\n";
  for (const Row& r : rows) {
    c.md << "| " << r.server << " | " << Fixed(r.p50, 2) << " | " << Fixed(r.p99, 2) << " | "
         << Fixed(r.max, 2) << " | " << r.lines << " | "
         << (r.set_aside_at ? std::to_string(r.set_aside_at) : "-") << " | " << r.model_calls
         << " |\n";
    if (r.p99 > deadline_s) {
      c.Note("deadline: " + r.server + ": the first sentence came after " + Fixed(r.p99, 2) +
             " s at p99, beyond the " + Fixed(deadline_s, 1) + " s deadline");
    }
  }
  c.md << "\n";
}

}  // namespace scadas::eval
