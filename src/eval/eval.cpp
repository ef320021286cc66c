// `scadas eval`: the paper's evaluation, measured in this run. This file only
// runs the sections (section_*.cpp) in order and writes report.md.
#include "scadas/eval/eval.hpp"

#include <algorithm>
#include <ostream>
#include <vector>

#include "eval_context.hpp"

namespace scadas {

namespace {

struct SectionEntry {
  const char* name;   // for --section
  const char* title;  // in the summary
  void (*run)(eval::Ctx&);
  int (*steps)(const EvalOptions&);
  // Run only when named (--section): minutes of audio to synthesise and hear,
  // kept out of the default run and so out of the tests' quick reports.
  bool on_request = false;
};

const std::vector<SectionEntry>& Sections() {
  using namespace eval;
  static const std::vector<SectionEntry> kSections = {
      {"speed", "speed table", SpeedTable, SpeedTableSteps},
      {"revisits", "revisit consistency", Revisits, RevisitsSteps},
      {"latency", "latency (local)", LocalLatency,
       [](const EvalOptions&) { return kLocalLatencySteps; }},
      {"model-latency", "latency (fake model)", ModelLatency,
       [](const EvalOptions&) { return kModelLatencySteps; }},
      {"tokens", "tokens", Tokens, [](const EvalOptions&) { return kTokensSteps; }},
      {"vision", "vision accuracy", VisionAccuracy,
       [](const EvalOptions&) { return kVisionAccuracySteps; }},
      {"adequacy", "adequacy guard", Adequacy, [](const EvalOptions&) { return kAdequacySteps; }},
      {"first-word", "time to first word", Streaming,
       [](const EvalOptions&) { return kStreamingSteps; }},
      {"deadline", "turn deadline", Deadline, [](const EvalOptions&) { return kDeadlineSteps; }},
      {"speech", "speech on board", Speech, SpeechSteps, /*on_request=*/true},
  };
  return kSections;
}

bool Selected(const EvalOptions& o, const SectionEntry& s) {
  if (o.sections.empty()) return !s.on_request;
  return std::find(o.sections.begin(), o.sections.end(), s.name) != o.sections.end();
}

}  // namespace

std::vector<std::string> EvalSectionNames() {
  std::vector<std::string> names;
  for (const SectionEntry& s : Sections()) names.push_back(s.name);
  return names;
}

Result<EvalSummary> RunEval(const EvalOptions& options, std::ostream& progress) {
  using namespace eval;
  for (const std::string& name : options.sections) {
    if (std::none_of(Sections().begin(), Sections().end(),
                     [&](const SectionEntry& s) { return name == s.name; }))
      return Status::InvalidArgument("eval: no section named '" + name + "'");
  }
  auto t0 = Clock::now();
  std::error_code ec;
  fs::create_directories(options.out_dir, ec);
  if (ec) return Status::IOError("cannot create " + options.out_dir + ": " + ec.message());
  EvalSummary summary;
  int steps = 0;
  for (const SectionEntry& s : Sections())
    if (Selected(options, s)) steps += s.steps(options);
  Progress bar(progress, steps);
  Ctx c(options, &bar, &summary);
  for (const SectionEntry& s : Sections()) {
    if (!Selected(options, s)) continue;
    // A section that throws is reported and the others still run.
    try {
      s.run(c);
      summary.sections.push_back(s.title);
    } catch (const std::exception& e) {
      c.Note(std::string(s.title) + " failed: " + e.what());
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
