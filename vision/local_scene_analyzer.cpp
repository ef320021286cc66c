// The local scene analyser: signal extraction (frame_signals.hpp) then a
// pure classification (scene_classification.hpp); plus the factory, the
// process tuning it applies, and the cost bench.
#include "scadas/vision/local_scene_analyzer.hpp"

#include <algorithm>
#include <ctime>
#include <numeric>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <utility>
#include <vector>

#include "frame_signals.hpp"
#include "image_decode.hpp"
#include "scadas/core/clock.hpp"
#include "scadas/core/process_tuning.hpp"
#include "scene_classification.hpp"

namespace scadas {
namespace {

using vision::DecodedImage;
using vision::DecodeFrame;

// CPU time of the process (all threads, OpenCV's included): unlike wall
// time it does not count the waits when other processes share the cores.
double ProcessCpuMs() {
  timespec ts{};
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &ts);
  return ts.tv_sec * 1e3 + ts.tv_nsec / 1e6;
}

// Monotonic milliseconds, for the analysis time the trace reports.
double Now() { return Clock::Real().MonoSeconds() * 1e3; }

class LocalSceneAnalyzer final : public SceneAnalyzer {
 public:
  explicit LocalSceneAnalyzer(LocalSceneAnalyzerOptions o) : options_(o) {}
  Result<SceneAnalysis> Analyze(const std::string& image) override {
    SceneSignals s;
    return AnalyzeFrame(image, options_, &s);
  }

 private:
  LocalSceneAnalyzerOptions options_;
};

}  // namespace

Result<SceneAnalysis> AnalyzeFrame(const std::string& image,
                                   const LocalSceneAnalyzerOptions& options, SceneSignals* s) {
  const double t0 = Now();
  Result<vision::FrameSignals> signals = vision::ExtractFrameSignals(image, options);
  if (!signals.ok()) return signals.status();
  vision::SceneClassification call = vision::ClassifyScene(*signals);
  *s = signals->scene;
  s->night = call.analysis.facts.light == Light::kNight;
  s->weather_novelty = call.weather_novelty;
  s->dry_evidence = call.dry_evidence;
  s->open_air = call.open_air;
  s->ms = Now() - t0;
  return std::move(call.analysis);
}

// Process-wide tuning for a frame loop: one thread for OpenCV, and keep
// freed frame buffers in the heap (glibc would return them to the kernel and
// take page faults again on the next frame: a fifth of the cost).
void TuneProcess(const LocalSceneAnalyzerOptions& o) {
  if (o.single_threaded) cv::setNumThreads(1);
  if (o.keep_buffers) KeepFrameBuffersInTheHeap();
}

std::unique_ptr<SceneAnalyzer> MakeLocalSceneAnalyzer(LocalSceneAnalyzerOptions options) {
  TuneProcess(options);
  return std::make_unique<LocalSceneAnalyzer>(options);
}

Result<VisionBenchResult> BenchLocalAnalyzer(const std::vector<std::string>& encoded, int width,
                                             int height, int rounds,
                                             const LocalSceneAnalyzerOptions& options) {
  if (encoded.empty()) return Status::InvalidArgument("no images to benchmark");
  if (width < kMinSide || height < kMinSide || rounds < 1) {
    return Status::InvalidArgument("bench needs a frame size of at least 32x32 and rounds >= 1");
  }
  std::vector<std::string> frames;
  for (const std::string& e : encoded) {
    Result<DecodedImage> d = DecodeFrame(e, width, kMinSide);
    if (!d.ok()) continue;
    cv::Mat sized;
    cv::resize(d->bgr, sized, cv::Size(width, height), 0, 0, cv::INTER_AREA);
    std::vector<uchar> buf;
    cv::imencode(".jpg", sized, buf, {cv::IMWRITE_JPEG_QUALITY, 90});
    frames.emplace_back(buf.begin(), buf.end());
  }
  if (frames.empty()) return Status::InvalidArgument("none of the images could be decoded");
  TuneProcess(options);
  std::vector<double> ms, cpu;
  SceneSignals s;
  for (int r = 0; r < rounds; ++r) {
    for (const std::string& f : frames) {
      double t0 = Now(), c0 = ProcessCpuMs();
      Result<SceneAnalysis> a = AnalyzeFrame(f, options, &s);
      cpu.push_back(ProcessCpuMs() - c0);
      ms.push_back(Now() - t0);
      if (!a.ok()) return a.status();
    }
  }
  std::sort(ms.begin(), ms.end());
  std::sort(cpu.begin(), cpu.end());
  VisionBenchResult out;
  out.frames = static_cast<int>(ms.size());
  out.median_ms = ms[ms.size() / 2];
  out.p90_ms = ms[std::min(ms.size() - 1, ms.size() * 9 / 10)];
  out.mean_ms = std::accumulate(ms.begin(), ms.end(), 0.0) / static_cast<double>(ms.size());
  out.max_ms = ms.back();
  out.cpu_median_ms = cpu[cpu.size() / 2];
  return out;
}

}  // namespace scadas
