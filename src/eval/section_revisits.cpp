// Section 2 of the report: revisit consistency. The same question asked at
// the same places on every pass, memory on and off: recorded sessions on the
// local backend and on the openai backend (its recorded model calls replayed
// offline), then laps of each scenario through the vision module
// (section_laps.cpp).
#include <algorithm>
#include <cmath>

#include "revisits.hpp"
#include "scadas/backends/local/local_modules.hpp"
#include "scadas/core/replay.hpp"
#include "scadas/memory/scene_memory.hpp"
#include "session_runner.hpp"

namespace scadas::eval {

std::string PlaceOf(const Telemetry& t) {
  double bucket = std::round(t.pos_m / kSamePlaceRadiusM) * kSamePlaceRadiusM;
  return t.edge + "@" + Fixed(bucket, 0);
}

void AddRecommendation(const TurnTrace& t, PlaceVisits* into) {
  if (t.metadata.intent != Intent::kRecommendSpeed || !t.proposal) return;
  if (!t.proposal->arguments.contains("speed")) return;
  std::string weather = t.scene ? std::string(ToString(t.scene->weather)) : "unknown";
  (*into)[{PlaceOf(t.telemetry), weather}].push_back(t.proposal->arguments["speed"].get<double>());
}

double Spread(const std::vector<double>& v) {
  if (v.size() < 3) return 0;  // one visit after the first: nothing to spread
  auto [lo, hi] = std::minmax_element(v.begin() + 1, v.end());
  return *hi - *lo;
}

std::string ListMph(const std::vector<double>& v) {
  std::string s;
  for (double x : v) s += (s.empty() ? "" : ", ") + Fixed(x, 0);
  return s;
}

void WorstSpreads::Add(const std::string& kind, double on, double off) {
  auto& w = by_kind[kind];
  w.first = std::max(w.first, on);
  w.second = std::max(w.second, off);
}

namespace {

const char* const kRevisitSessions[] = {"fog_revisits.jsonl", "revisit.jsonl"};

struct SessionVisits {
  PlaceVisits visits;
  int fell_back = 0;  // openai turns a recording did not answer
};

// One recorded session on `backend` with a fresh memory (or none).
Result<SessionVisits> RunRecorded(Ctx& c, const std::string& backend, const std::string& file,
                                  const std::vector<ReplayTurn>& turns, bool memory_on) {
  std::unique_ptr<SceneMemory> memory;
  if (memory_on) {
    Result<std::unique_ptr<SceneMemory>> m =
        FreshSessionMemory(c.scratch.path, backend + "-" + fs::path(file).filename().string());
    if (!m.ok()) return m.status();
    memory = std::move(*m);
  }
  ReasoningBackend b;
  if (backend == "openai") {
    OpenAiBackendOptions o;
    o.local_modules = MakeLocalModules;
    o.replay_dir =
        RecordingDirFor(DefaultRecordingsDir(SourceDir(c.o.source_dir)), file, memory_on).string();
    Result<ReasoningBackend> r = OpenAiSessionBackend(o);
    if (!r.ok()) return r.status();
    b = std::move(*r);
  } else {
    b = LocalSessionBackend(SpeedPolicyParams{});
  }
  Result<std::vector<TurnTrace>> traces = RunSession(file, turns, std::move(b), memory.get());
  if (!traces.ok()) return traces.status();
  SessionVisits out;
  for (const TurnTrace& t : *traces) {
    AddRecommendation(t, &out.visits);
    out.fell_back += t.fell_back;
  }
  return out;
}

void RecordedSessions(Ctx& c, std::ofstream& csv, WorstSpreads* worst) {
  const fs::path sessions = fs::path(SourceDir(c.o.source_dir)) / "data" / "sessions";
  int fell_back = 0;
  for (const char* backend : {"local", "openai"}) {
    for (const char* name : kRevisitSessions) {
      std::string file = (sessions / name).string();
      Result<std::vector<ReplayTurn>> turns = ReadReplayFile(file);
      Result<SessionVisits> on = turns.ok() ? RunRecorded(c, backend, file, *turns, true)
                                            : Result<SessionVisits>(turns.status());
      Result<SessionVisits> off = on.ok() ? RunRecorded(c, backend, file, *turns, false) : on;
      c.progress->Step(std::string("revisits: ") + name + " (" + backend + ")");
      if (!off.ok()) {
        c.Note(std::string(name) + " on the " + backend + " backend: " + off.status().message());
        continue;
      }
      if (std::string(backend) == "openai") fell_back += on->fell_back + off->fell_back;
      for (const auto& [key, v_on] : on->visits) {
        const std::vector<double>& v_off = off->visits[key];
        if (v_on.size() < 2) continue;  // visited once: not a revisit
        double s_on = Spread(v_on), s_off = Spread(v_off);
        worst->Add(std::string(backend) + " backend, recorded sessions", s_on, s_off);
        c.md << "| " << name << " | " << backend << " | " << key.first << " | " << key.second
             << " | " << v_on.size() << " | " << ListMph(v_on) << " | " << Fixed(s_on, 0) << " | "
             << ListMph(v_off) << " | " << Fixed(s_off, 0) << " |\n";
        for (bool m : {true, false}) {
          const std::vector<double>& v = m ? v_on : v_off;
          for (size_t i = 0; i < v.size(); ++i) {
            csv << name << "," << backend << "," << key.first << "," << key.second << ","
                << (m ? "on" : "off") << "," << i + 1 << "," << v[i] << ",,\n";
          }
        }
      }
    }
  }
  c.md << "\n";
  // The recorded replies carry the backend; a stale recording would quietly
  // turn these rows into the local backend's.
  if (fell_back > 0) {
    c.Note(std::to_string(fell_back) +
           " openai turns had no recorded answer and fell back to the local backend: the "
           "recording in data/eval/recorded is stale (see its README to re-record).");
  }
}

}  // namespace

int RevisitsSteps(const EvalOptions& o) {
  return 2 * static_cast<int>(std::size(kRevisitSessions)) + static_cast<int>(o.scenarios.size());
}

void Revisits(Ctx& c) {
  c.md << "## 2. Revisit consistency\n\n"
       << "The same question asked at the same places on every pass, the driver deciding each "
          "time, with a fresh scene memory (memory on) and without one. Spread = max - min of "
          "the recommendations at a place after the first visit (the first proposal precedes "
          "any decision of the driver there). The paper reports that its recommendations "
          "drifted on revisits; it gives no spread figure.\n\n"
       << "### Recorded sessions\n\n"
       << "data/sessions on the local backend, and on the openai backend with every model call "
          "answered offline from data/eval/recorded (what `scadas eval consistency --backend "
          "openai` replays). Those calls were recorded over HTTP against the scripted fake "
          "model of src/model_server (a test double, not an LLM: no model endpoint is reachable "
          "here), so the openai rows show the backend's plumbing (memory in the prompt, the "
          "guard, record/replay) keeping the revisit rule, not a language model's "
          "consistency.\n\n"
       << "| session | backend | place | weather | visits | memory on (mph) | spread on | memory "
          "off (mph) | spread off |\n|---|---|---|---|---|---|---|---|---|\n";
  std::ofstream csv = c.Csv("revisits.csv");
  csv << "session,backend,place,weather,memory,visit,recommended_mph,true_visibility_m,"
         "vision_visibility_m\n";
  WorstSpreads worst;
  RecordedSessions(c, csv, &worst);
  LapRevisits(c, csv, &worst);
  c.md << "Largest spread at any place:\n\n| runs | memory on (mph) | memory off (mph) |\n"
       << "|---|---|---|\n";
  for (const auto& [kind, w] : worst.by_kind) {
    c.md << "| " << kind << " | " << Fixed(w.first, 0) << " | " << Fixed(w.second, 0) << " |\n";
  }
  c.md << "\n";
}

}  // namespace scadas::eval
