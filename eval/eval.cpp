// `scadas eval`: the paper's evaluation, measured in this run. This file only
// runs the sections (section_*.cpp) in order and writes report.md.
#include "scadas/eval.hpp"

#include <ostream>

#include "eval_context.hpp"

namespace scadas {

Result<EvalSummary> RunEval(const EvalOptions& options, std::ostream& progress) {
  using namespace eval;
  auto t0 = Clock::now();
  std::error_code ec;
  fs::create_directories(options.out_dir, ec);
  if (ec) return Status::IOError("cannot create " + options.out_dir + ": " + ec.message());
  EvalSummary summary;
  int steps = SpeedTableSteps(options) + RevisitsSteps(options) + kLocalLatencySteps +
              kModelLatencySteps + kTokensSteps + kVisionAccuracySteps + kAdequacySteps +
              kStreamingSteps;
  Progress bar(progress, steps);
  Ctx c(options, &bar, &summary);
  using Section = void (*)(Ctx&);
  const std::pair<const char*, Section> sections[] = {
      {"speed table", SpeedTable},
      {"revisit consistency", Revisits},
      {"latency (local)", LocalLatency},
      {"latency (fake model)", ModelLatency},
      {"tokens", Tokens},
      {"vision accuracy", VisionAccuracy},
      {"adequacy guard", Adequacy},
      {"time to first word", Streaming},
  };
  for (const auto& [title, run] : sections) {
    // A section that throws is reported and the others still run.
    try {
      run(c);
      summary.sections.push_back(title);
    } catch (const std::exception& e) {
      c.Note(std::string(title) + " failed: " + e.what());
    }
  }
  bar.Finish();
  summary.wall_s = SecondsSince(t0);
  fs::path report = c.out / "report.md";
  std::ofstream out(report);
  out << "# scadas eval\n\n"
      << "The SC-ADAS paper's evaluation reproduced on this machine"
      << (options.quick ? " (--quick: fewer frames and turns, model delays scaled down)" : "")
      << ". Each section says which backend it ran: the local one, or the openai one against "
         "the fake model on loopback or answered from the recorded sessions (so --backend "
      << options.backend << " changes nothing here). Every figure below was measured by this run, "
      << "in " << Fixed(summary.wall_s, 1) << " s wall time. CSV files and plots sit beside this "
      << "report.\n\n"
      << c.md.str();
  if (!out) return Status::IOError("cannot write " + report.string());
  summary.report_path = report.string();
  summary.files.push_back(report.string());
  return summary;
}

}  // namespace scadas
