// scadas eval: the paper's evaluation (report.md, CSV, PNG plots), and
// scadas eval consistency: the recommendation regression check.
#include <filesystem>
#include <fstream>
#include <iostream>
#include <memory>

#include "cli_common.hpp"
#include "scadas/eval.hpp"

namespace scadas::cli {
namespace {

struct EvalCliOptions {
  std::string out = "eval-out";
  std::vector<std::string> scenarios = {"highway", "downtown"};
  bool quick = false;
  std::string baseline;
  std::string write_baseline;
  std::vector<std::string> sessions;
};

int RunEvalReport(const GlobalOptions& g, const EvalCliOptions& o) {
  EvalOptions eo;
  eo.out_dir = o.out;
  eo.backend = g.backend;
  eo.scenarios = o.scenarios;
  eo.quick = o.quick;
  Result<EvalSummary> s = RunEval(eo, std::cerr);
  if (!s.ok()) return Fail(s.status().message());
  for (const std::string& n : s->notes) std::cerr << "scadas eval: note: " << n << "\n";
  std::cout << "wrote " << s->report_path << " (" << s->files.size() << " files, "
            << s->sections.size() << " sections) in " << static_cast<int>(s->wall_s + 0.5)
            << " s\n";
  return kExitOk;
}

int RunConsistency(const EvalCliOptions& o) {
  if (o.baseline.empty() == o.write_baseline.empty()) {
    return Fail("eval consistency: give exactly one of --baseline FILE or --write-baseline FILE");
  }
  ConsistencyOptions co;
  co.base_dir = std::filesystem::current_path().string();
  co.sessions = o.sessions;
  if (co.sessions.empty()) {
    // The repository's recorded sessions; names relative to it so the
    // baseline reads the same from any checkout.
    co.base_dir = SCADAS_SOURCE_DIR_FOR_CLI;
    co.sessions = DefaultConsistencySessions(co.base_dir);
  }
  if (co.sessions.empty()) return Fail("eval consistency: no sessions to run");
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
  CLI::App* cons = sub->add_subcommand(
      "consistency",
      "Re-run recorded sessions and compare every recommendation and command with a baseline "
      "(exit 1 with a diff when any differs)");
  cons->add_option("--baseline", opts->baseline, "Baseline JSON to compare against")
      ->check(CLI::ExistingFile);
  cons->add_option("--write-baseline", opts->write_baseline, "Write a new baseline JSON here");
  cons->add_option("sessions", opts->sessions,
                   "Replay files to run (default: the repository's data/sessions/*.jsonl)");
  *run = [&g, opts, cons] {
    if (cons->parsed()) return RunConsistency(*opts);
    return RunEvalReport(g, *opts);
  };
}

}  // namespace scadas::cli
