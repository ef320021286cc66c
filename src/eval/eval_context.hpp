// Private to eval/: what the report's sections share (the output directory,
// the Markdown being written, the progress bar, a scratch directory) and the
// small numeric helpers they all use.
#pragma once

#include <chrono>
#include <filesystem>
#include <fstream>
#include <iosfwd>
#include <optional>
#include <sstream>
#include <string>
#include <vector>

#include "scadas/eval/eval.hpp"
#include "scadas/sim/camera_renderer.hpp"
#include "scadas/vision/vision_eval.hpp"

namespace scadas::eval {

namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;

double SecondsSince(Clock::time_point t0);
std::string Fixed(double v, int digits = 1);
double Median(std::vector<double> v);
double Mean(const std::vector<double>& v);
// The q-quantile (0..1) by the nearest-rank method; 0 for no values.
double Percentile(std::vector<double> v, double q);

// A one-line progress bar redrawn in place: "[#####.....]  50%  latency".
class Progress {
 public:
  Progress(std::ostream& out, int total);
  void Step(const std::string& what);  // one unit of work done
  void Show(const std::string& what);  // a new label, no progress
  void Finish();

 private:
  void Draw(const std::string& what);
  std::ostream& out_;
  int total_;
  int done_ = 0;
};

// A fresh directory under the system temp dir, removed with everything in it
// on scope exit (scene memories of one run, never reused by the next).
struct ScratchDir {
  fs::path path;
  ScratchDir();
  ~ScratchDir();
  ScratchDir(const ScratchDir&) = delete;
  ScratchDir& operator=(const ScratchDir&) = delete;
};

// The repository the run reads data/ from (EvalOptions::source_dir, or the
// tree this binary was built from).
std::string SourceDir(const std::string& configured);

struct Ctx {
  const EvalOptions& o;
  fs::path out;
  Progress* progress;
  EvalSummary* summary;
  std::ostringstream md;
  ScratchDir scratch;
  std::vector<LabelledFrame> rendered;  // section 1's frames, scored again in section 5

  Ctx(const EvalOptions& options, Progress* bar, EvalSummary* s)
      : o(options), out(options.out_dir), progress(bar), summary(s) {}
  void Wrote(const std::string& file);
  // A remark in the report (as a quote) and in EvalSummary::notes.
  void Note(const std::string& n);
  std::ofstream Csv(const std::string& name);  // DIR/name, listed as written
  // Draws DIR/name.png and links it from the report, or notes why not.
  void PlotOrNote(const std::string& name, const std::string& script, int w = 900, int h = 540);
};

// A scenario's first synthetic frame (day), rendered. On failure the report
// notes why and the section skips what needed the frame.
struct RenderedScenario {
  SyntheticFrame scene;
  RenderedFrame frame;
};
std::optional<RenderedScenario> RenderScenario(Ctx& c, const std::string& scenario,
                                               Weather weather);

// The report's sections, in order. Each writes its Markdown into c.md, its
// CSV and plots into c.out, and steps the progress bar kSectionSteps times.
void SpeedTable(Ctx& c);
void Revisits(Ctx& c);
void LocalLatency(Ctx& c);
void ModelLatency(Ctx& c);
void Tokens(Ctx& c);
void VisionAccuracy(Ctx& c);
void Adequacy(Ctx& c);
void Streaming(Ctx& c);
void Deadline(Ctx& c);
void Speech(Ctx& c);

// Progress steps each section takes (the bar's total is their sum).
int SpeedTableSteps(const EvalOptions& o);
int RevisitsSteps(const EvalOptions& o);
constexpr int kLocalLatencySteps = 1;
constexpr int kModelLatencySteps = 4;
constexpr int kTokensSteps = 2;
constexpr int kVisionAccuracySteps = 2;
constexpr int kAdequacySteps = 2;
constexpr int kStreamingSteps = 3;
constexpr int kDeadlineSteps = 4;
int SpeechSteps(const EvalOptions& o);

}  // namespace scadas::eval
