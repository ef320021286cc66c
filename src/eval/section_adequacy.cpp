// Section 6 of the report: model answers the adequacy guard refused, per
// module. The recorded sessions (a model that does its job: nothing refused)
// beside a weak model on loopback that answers every module with
// well-formed, useless JSON (the refiner "unknown", the responder "It's a
// spect." with no proposal), as a small local model does: the guard's
// fallbacks, and whether the driver still heard the local recommendation.
#include <algorithm>
#include <map>

#include "eval_context.hpp"
#include "fake_model.hpp"
#include "scadas/backends/local/local_modules.hpp"
#include "scadas/model_server/chat_test_server.hpp"
#include "scadas/model_server/scripted_chat_model.hpp"
#include "session_runner.hpp"

namespace scadas::eval {
namespace {

const char* const kModules[] = {"refiner", "vision", "actuator", "responder"};

struct Tally {
  int turns = 0;
  std::map<std::string, int> fallbacks;  // per module
  int recommend_turns = 0;
  int recommend_with_proposal = 0;  // the driver heard a value to confirm
};

void Add(const std::vector<TurnTrace>& traces, Tally* t) {
  for (const TurnTrace& tr : traces) {
    t->turns++;
    for (const char* m : kModules) {
      auto it = tr.modules.find(m);
      if (it != tr.modules.end()) t->fallbacks[m] += it->second.fallbacks;
    }
    if (tr.metadata.intent == Intent::kRecommendSpeed) {
      t->recommend_turns++;
      t->recommend_with_proposal += tr.proposal.has_value();
    }
  }
}

// The sessions without camera frames (the weak model's vision is beside
// the point here, and frames would make this section slow).
std::vector<std::string> Sessions(Ctx& c) {
  std::vector<std::string> out;
  fs::path dir = fs::path(SourceDir(c.o.source_dir)) / "data" / "sessions";
  for (const auto& e : fs::directory_iterator(dir)) {
    std::string name = e.path().filename().string();
    if (e.path().extension() == ".jsonl" && name.find("frames") == std::string::npos)
      out.push_back(e.path().string());
  }
  std::sort(out.begin(), out.end());
  return out;
}

// Runs every session with a fresh memory on `make`'s backend.
template <typename MakeBackend>
Status RunAll(Ctx& c, const std::string& label, MakeBackend make, Tally* t) {
  for (const std::string& file : Sessions(c)) {
    Result<std::vector<ReplayTurn>> turns = ReadReplayFile(file);
    if (!turns.ok()) return turns.status();
    Result<std::unique_ptr<SceneMemory>> memory =
        FreshSessionMemory(c.scratch.path, label + "-" + fs::path(file).filename().string());
    if (!memory.ok()) return memory.status();
    Result<ReasoningBackend> b = make(file);
    if (!b.ok()) return b.status();
    Result<std::vector<TurnTrace>> traces = RunSession(file, *turns, std::move(*b), memory->get());
    if (!traces.ok()) return traces.status();
    Add(*traces, t);
  }
  return Status::Ok();
}

}  // namespace

void Adequacy(Ctx& c) {
  c.md << "## 6. Model answers the adequacy guard refused\n\n"
       << "Each module's answer is held against what the turn needs, the local module's answer "
          "as the floor (docs/openai.md, \"The adequacy guard\"); a refused answer is replaced by "
          "the local one and counted per module. The session files without camera frames, each "
          "with a fresh scene memory: on the openai backend answered from the recorded sessions "
          "(a model doing its job), and against a weak model on loopback that answers every "
          "module with well-formed but useless JSON (the refiner `unknown`, the responder "
          "`{\"reply\": \"It's a spect.\", \"proposal\": null}`, the actuator no call), as a "
          "small local model often does; the local backend for reference.\n\n";
  std::vector<std::pair<std::string, Tally>> rows;

  Tally recorded;
  Status s = RunAll(
      c, "recorded",
      [&](const std::string& file) {
        OpenAiBackendOptions o;
        o.local_modules = MakeLocalModules;
        o.replay_dir =
            RecordingDirFor(DefaultRecordingsDir(SourceDir(c.o.source_dir)), file, true).string();
        return OpenAiSessionBackend(o);
      },
      &recorded);
  c.progress->Step("adequacy: recorded");
  if (!s.ok()) c.Note("adequacy, recorded sessions: " + s.message());
  rows.emplace_back("openai: recorded sessions", recorded);

  testing::ScriptedChatModel weak;
  weak.override_reply = [](const std::string& module,
                           const nlohmann::json&) -> std::optional<testing::CannedReply> {
    if (module == "refiner")
      return testing::TextReply(R"({"intent":"unknown","slots":{},"refined":"?"})");
    if (module == "responder")
      return testing::TextReply(R"({"reply":"It's a spect.","proposal":null})");
    if (module == "actuator") return testing::TextReply(R"({"reply":"It's a spect."})");
    return std::nullopt;
  };
  testing::ChatTestServer server(std::ref(weak));
  Tally weak_tally;
  s = RunAll(
      c, "weak",
      [&](const std::string&) {
        return OpenAiSessionBackend(FakeBackendOptions(server, HistoryMode::kBounded, 1));
      },
      &weak_tally);
  c.progress->Step("adequacy: weak model");
  if (!s.ok()) c.Note("adequacy, weak model: " + s.message());
  rows.emplace_back("openai: weak model on loopback", weak_tally);

  Tally local;
  s = RunAll(
      c, "local",
      [&](const std::string&) {
        return Result<ReasoningBackend>(LocalSessionBackend(SpeedPolicyParams{}));
      },
      &local);
  if (!s.ok()) c.Note("adequacy, local backend: " + s.message());
  rows.emplace_back("local backend", local);

  std::ofstream csv = c.Csv("adequacy.csv");
  csv << "run,turns,refiner,vision,actuator,responder,recommend_turns,recommend_with_proposal\n";
  c.md << "| run | turns | refiner refused | vision refused | actuator refused | responder refused "
          "| speed questions answered with a proposal |\n|---|---|---|---|---|---|---|\n";
  for (auto& [label, t] : rows) {
    csv << label << "," << t.turns;
    c.md << "| " << label << " | " << t.turns;
    for (const char* m : kModules) {
      csv << "," << t.fallbacks[m];
      c.md << " | " << t.fallbacks[m];
    }
    csv << "," << t.recommend_turns << "," << t.recommend_with_proposal << "\n";
    c.md << " | " << t.recommend_with_proposal << " of " << t.recommend_turns << " |\n";
  }
  c.md << "\n";
  if (weak_tally.recommend_with_proposal < local.recommend_with_proposal) {
    c.Note(
        "the weak model left the driver with fewer recommendations than the local backend: "
        "the adequacy guard let a useless reply through");
  }
}

}  // namespace scadas::eval
