#include "eval_context.hpp"

#include <algorithm>
#include <cmath>
#include <iomanip>
#include <ostream>
#include <random>

#include "plot.hpp"

#ifndef SCADAS_SOURCE_DIR
#define SCADAS_SOURCE_DIR "."
#endif

namespace scadas::eval {

double SecondsSince(Clock::time_point t0) {
  return std::chrono::duration<double>(Clock::now() - t0).count();
}

std::string Fixed(double v, int digits) {
  std::ostringstream s;
  s << std::fixed << std::setprecision(digits) << v;
  return s.str();
}

double Median(std::vector<double> v) {
  if (v.empty()) return 0;
  std::sort(v.begin(), v.end());
  size_t n = v.size();
  return n % 2 ? v[n / 2] : (v[n / 2 - 1] + v[n / 2]) / 2;
}

double Mean(const std::vector<double>& v) {
  if (v.empty()) return 0;
  double s = 0;
  for (double x : v) s += x;
  return s / static_cast<double>(v.size());
}

double Percentile(std::vector<double> v, double q) {
  if (v.empty()) return 0;
  std::sort(v.begin(), v.end());
  const size_t i = static_cast<size_t>(std::ceil(q * static_cast<double>(v.size()))) - 1;
  return v[std::min(i, v.size() - 1)];
}

Progress::Progress(std::ostream& out, int total) : out_(out), total_(std::max(total, 1)) {}

void Progress::Step(const std::string& what) {
  ++done_;
  Draw(what);
}

void Progress::Show(const std::string& what) { Draw(what); }

void Progress::Finish() { out_ << "\n" << std::flush; }

void Progress::Draw(const std::string& what) {
  constexpr int kWidth = 30;
  int filled = std::min(kWidth, done_ * kWidth / total_);
  out_ << "\r[" << std::string(filled, '#') << std::string(kWidth - filled, '.') << "] "
       << std::setw(3) << std::min(100, done_ * 100 / total_) << "%  " << std::left << std::setw(48)
       << what.substr(0, 48) << std::right << std::flush;
}

ScratchDir::ScratchDir() {
  std::random_device rd;
  path = fs::temp_directory_path() / ("scadas-eval-" + std::to_string(rd()) + std::to_string(rd()));
  fs::create_directories(path);
}

ScratchDir::~ScratchDir() {
  std::error_code ec;
  fs::remove_all(path, ec);
}

std::string SourceDir(const std::string& configured) {
  return configured.empty() ? SCADAS_SOURCE_DIR : configured;
}

void Ctx::Wrote(const std::string& file) { summary->files.push_back((out / file).string()); }

void Ctx::Note(const std::string& n) {
  summary->notes.push_back(n);
  md << "> " << n << "\n\n";
}

std::ofstream Ctx::Csv(const std::string& name) {
  Wrote(name);
  return std::ofstream(out / name);
}

void Ctx::PlotOrNote(const std::string& name, const std::string& script, int w, int h) {
  Status s = Plot(out.string(), name, script, w, h);
  if (s.ok()) {
    Wrote(name + ".png");
    md << "![" << name << "](" << name << ".png)\n\n";
  } else {
    Note("plot " + name + ".png not drawn: " + s.message());
  }
}

std::optional<RenderedScenario> RenderScenario(Ctx& c, const std::string& scenario,
                                               Weather weather) {
  Result<SyntheticFrame> scene = SyntheticScenarioFrame(scenario, weather, false, 0);
  Result<RenderedFrame> frame =
      scene.ok() ? RenderCameraFrame(scene->view) : Result<RenderedFrame>(scene.status());
  if (!frame.ok()) {
    c.Note("render: " + frame.status().message());
    return std::nullopt;
  }
  return RenderedScenario{*scene, std::move(*frame)};
}

}  // namespace scadas::eval
