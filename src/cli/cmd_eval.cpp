// scadas eval: the paper's evaluation (report.md, CSV, PNG plots), and
// scadas eval consistency: the recommendation regression check.
#include <filesystem>
#include <fstream>
#include <iostream>
#include <memory>

#include "cli_common.hpp"
#include "scadas/core/realdata.hpp"
#include "scadas/eval/eval.hpp"

namespace scadas::cli {
namespace {

struct EvalCliOptions {
  std::string out = "eval-out";
  std::vector<std::string> scenarios = {"highway", "downtown"};
  bool quick = false;
  std::vector<std::string> sections;
  std::string baseline;
  std::string write_baseline;
  std::vector<std::string> sessions;
  std::string recordings;  // "" = the repository's data/eval/recorded
  std::string record_out;  // eval record: "" = the repository's data/eval/recorded
  bool fake_model = false;
};

// The sessions given, or the repository's own (names then relative to it, so
// a baseline reads the same from any checkout); *base_dir is set to match.
std::vector<std::string> SessionsOrDefault(const EvalCliOptions& o, std::string* base_dir) {
  *base_dir = std::filesystem::current_path().string();
  if (!o.sessions.empty()) return o.sessions;
  *base_dir = SCADAS_SOURCE_DIR_FOR_CLI;
  return DefaultConsistencySessions(*base_dir);
}

int RunEvalReport(const GlobalOptions& g, const EvalCliOptions& o) {
  EvalOptions eo;
  eo.out_dir = o.out;
  eo.backend = g.backend;
  eo.scenarios = o.scenarios;
  eo.quick = o.quick;
  eo.sections = o.sections;
  Result<EvalSummary> s = RunEval(eo, std::cerr);
  if (!s.ok()) return Fail(s.status().message());
  for (const std::string& n : s->notes) std::cerr << "scadas eval: note: " << n << "\n";
  std::cout << "wrote " << s->report_path << " (" << s->files.size() << " files, "
            << s->sections.size() << " sections) in " << static_cast<int>(s->wall_s + 0.5)
            << " s\n";
  return kExitOk;
}

int RunConsistency(const GlobalOptions& g, const EvalCliOptions& o) {
  if (o.baseline.empty() == o.write_baseline.empty()) {
    return Fail("eval consistency: give exactly one of --baseline FILE or --write-baseline FILE");
  }
  ConsistencyOptions co;
  co.sessions = SessionsOrDefault(o, &co.base_dir);
  if (co.sessions.empty()) return Fail("eval consistency: no sessions to run");
  co.backend = g.backend;
  if (g.backend == "openai") {
    // Offline, from the recorded set; it holds each session with and without memory.
    co.recordings_dir =
        o.recordings.empty() ? DefaultRecordingsDir(SCADAS_SOURCE_DIR_FOR_CLI) : o.recordings;
    co.without_memory_too = true;
  }
  Result<nlohmann::json> now = RunConsistencySessions(co);
  if (!now.ok()) return Fail(now.status().message());
  if (!o.write_baseline.empty()) {
    std::ofstream out(o.write_baseline);
    out << now->dump(1) << "\n";
    if (!out) return Fail("cannot write " + o.write_baseline);
    std::cout << "wrote " << o.write_baseline << " (" << (*now)["sessions"].size()
              << " sessions)\n";
    return kExitOk;
  }
  std::ifstream in(o.baseline);
  if (!in) return Fail("cannot read baseline " + o.baseline);
  nlohmann::json baseline = nlohmann::json::parse(in, nullptr, false);
  if (baseline.is_discarded()) return Fail(o.baseline + ": not JSON");
  std::vector<std::string> diffs = DiffConsistency(baseline, *now);
  int turns = 0;
  for (const auto& s : (*now)["sessions"]) turns += static_cast<int>(s["turns"].size());
  if (diffs.empty()) {
    std::cout << "consistent: " << (*now)["sessions"].size() << " sessions, " << turns
              << " turns match " << o.baseline << "\n";
    return kExitOk;
  }
  std::cout << "INCONSISTENT: " << diffs.size() << " difference(s) from " << o.baseline << "\n";
  for (const std::string& d : diffs) std::cout << "  " << d << "\n";
  return 1;
}

int RunRecord(const GlobalOptions& g, const EvalCliOptions& o) {
  RecordOptions ro;
  std::string base_dir;
  ro.sessions = SessionsOrDefault(o, &base_dir);
  if (ro.sessions.empty()) return Fail("eval record: no sessions to record");
  ro.out_dir =
      o.record_out.empty() ? DefaultRecordingsDir(SCADAS_SOURCE_DIR_FOR_CLI) : o.record_out;
  ro.fake_model = o.fake_model;
  if (o.fake_model) {
    // The OpenAI reference envelopes, when the real-data folder is here.
    if (std::optional<std::filesystem::path> real = RealDataDir())
      ro.envelopes_dir = (*real / "openai").string();
  } else {
    Result<LlmConfig> config = LlmConfigFromEnv(g.llm);
    if (!config.ok()) {
      return Fail("eval record: " + config.status().message() +
                  " (or --fake-model to record against the scripted test double)");
    }
    ro.config = *config;
  }
  Result<RecordSummary> s = RecordSessions(ro);
  if (!s.ok()) return Fail(s.status().message());
  for (const std::string& f : s->fallbacks) std::cerr << "scadas eval record: note: " << f << "\n";
  std::cout << "recorded " << s->calls << " model calls over " << s->runs
            << " runs (sessions with and without memory) into " << ro.out_dir
            << (o.fake_model ? std::string(" from the scripted fake model") +
                                   (s->real_envelopes ? " in real OpenAI response envelopes" : "")
                             : std::string(" from ") + ro.config.model)
            << "\n";
  return kExitOk;
}

}  // namespace

void RegisterEval(CLI::App& app, const GlobalOptions& g, Runner* run) {
  auto opts = std::make_shared<EvalCliOptions>();
  CLI::App* sub = app.add_subcommand(
      "eval", "Reproduce the paper's evaluation: DIR/report.md with tables, CSV and PNG plots");
  sub->add_option("--out", opts->out, "Output directory")->capture_default_str();
  sub->add_option("--scenario", opts->scenarios, "Scenarios for the speed table")
      ->check(CLI::IsMember({"highway", "downtown"}))
      ->capture_default_str();
  sub->add_flag("--quick", opts->quick,
                "Fewer frames and turns, model delays scaled down 20x (seconds, for tests)");
  sub->add_option("--section", opts->sections,
                  "Run only this section (repeatable; default all but speech, which runs only "
                  "when named): " +
                      JoinNames(EvalSectionNames()))
      ->check(CLI::IsMember(EvalSectionNames()));
  CLI::App* cons = sub->add_subcommand(
      "consistency",
      "Re-run recorded sessions and compare every recommendation and command with a baseline "
      "(exit 1 with a diff when any differs)");
  cons->add_option("--baseline", opts->baseline, "Baseline JSON to compare against")
      ->check(CLI::ExistingFile);
  cons->add_option("--write-baseline", opts->write_baseline, "Write a new baseline JSON here");
  cons->add_option("--recordings", opts->recordings,
                   "--backend openai: the recorded model calls to answer from (default: the "
                   "repository's data/eval/recorded)")
      ->check(CLI::ExistingDirectory);
  cons->add_option("sessions", opts->sessions,
                   "Replay files to run (default: the repository's data/sessions/*.jsonl)");
  CLI::App* rec = sub->add_subcommand(
      "record",
      "Run the sessions on the openai backend, with and without scene memory, saving every model "
      "call for `eval consistency --backend openai`");
  rec->add_option("--out", opts->record_out,
                  "Recording directory (default: the repository's data/eval/recorded)");
  rec->add_flag("--fake-model", opts->fake_model,
                "Record against the scripted fake model on loopback (a test double, not an LLM) "
                "instead of the endpoint OPENAI_BASE_URL / AZURE_OPENAI_ENDPOINT configure");
  rec->add_option("sessions", opts->sessions,
                  "Replay files to record (default: the repository's data/sessions/*.jsonl)");
  *run = [&g, opts, cons, rec] {
    if (cons->parsed()) return RunConsistency(g, *opts);
    if (rec->parsed()) return RunRecord(g, *opts);
    return RunEvalReport(g, *opts);
  };
}

}  // namespace scadas::cli
