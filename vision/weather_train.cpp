#include "scadas/vision/weather_train.hpp"

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <random>

#include "scadas/core/file_bytes.hpp"

namespace scadas::vision {

Result<std::string> JitterFrame(const std::string& encoded, std::uint32_t seed) {
  std::vector<uchar> in(encoded.begin(), encoded.end());
  cv::Mat img = cv::imdecode(in, cv::IMREAD_COLOR);
  if (img.empty()) return Status::InvalidArgument("cannot decode the frame to jitter");
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(0, 1);
  auto range = [&](double a, double b) { return a + (b - a) * u(rng); };
  // Crop (keeps the horizon roughly where a dash camera has it).
  const double crop = range(0.88, 1.0);
  const int cw = static_cast<int>(img.cols * crop), ch = static_cast<int>(img.rows * crop);
  const int x0 = static_cast<int>((img.cols - cw) * u(rng));
  const int y0 = static_cast<int>((img.rows - ch) * range(0.3, 0.7));
  cv::Mat f;
  img(cv::Rect(x0, y0, cw, ch)).convertTo(f, CV_32FC3, 1 / 255.0);
  // White balance, exposure, gamma, contrast about the mean.
  const cv::Scalar wb(range(0.85, 1.15), range(0.95, 1.05), range(0.85, 1.15));
  cv::multiply(f, wb, f);
  f *= range(0.7, 1.25);
  cv::pow(cv::max(f, 0.0), range(0.75, 1.35), f);
  const cv::Scalar m = cv::mean(f);
  const double k = range(0.7, 1.2);
  f = (f - m) * k + m;
  cv::Mat bytes;
  f.convertTo(bytes, CV_8UC3, 255);
  // Saturation.
  cv::Mat hsv;
  cv::cvtColor(bytes, hsv, cv::COLOR_BGR2HSV);
  std::vector<cv::Mat> c;
  cv::split(hsv, c);
  c[1].convertTo(c[1], CV_8U, range(0.6, 1.3));
  cv::merge(c, hsv);
  cv::cvtColor(hsv, bytes, cv::COLOR_HSV2BGR);
  const double r = u(rng);
  if (r < 0.3) {
    cv::GaussianBlur(bytes, bytes, cv::Size(0, 0), range(0.5, 1.5));
  } else if (r < 0.6) {
    cv::Mat noise(bytes.size(), CV_16SC3), b16;
    cv::theRNG().state = seed;  // randn draws from OpenCV's generator
    cv::randn(noise, cv::Scalar::all(0), cv::Scalar::all(range(2, 6)));
    bytes.convertTo(b16, CV_16SC3);
    b16 += noise;
    b16.convertTo(bytes, CV_8UC3);
  }
  std::vector<uchar> out;
  if (!cv::imencode(".jpg", bytes, out,
                    {cv::IMWRITE_JPEG_QUALITY, static_cast<int>(range(50, 95))})) {
    return Status::Internal("JPEG encoding failed");
  }
  return std::string(out.begin(), out.end());
}

std::vector<WeatherSample> SamplesFromFrames(const std::vector<LabelledFrame>& frames,
                                             const std::string& source, int jitter_copies,
                                             double weight, std::uint32_t seed, int* skipped) {
  std::vector<WeatherSample> out;
  LocalSceneAnalyzerOptions options;
  options.detect_pedestrians = false;  // weather does not need them
  int skip = 0;
  std::uint32_t next = seed;
  for (const LabelledFrame& lf : frames) {
    if (!lf.weather || ClassOfWeather(*lf.weather) < 0) continue;
    std::string bytes = lf.bytes;
    if (bytes.empty()) {
      Result<std::string> b = ReadFileBytes(lf.file);
      if (!b.ok()) {
        ++skip;
        continue;
      }
      bytes = std::move(*b);
    }
    for (int copy = 0; copy <= jitter_copies; ++copy) {
      std::string frame = bytes;
      if (copy > 0) {
        Result<std::string> j = JitterFrame(bytes, next++);
        if (!j.ok()) continue;
        frame = std::move(*j);
      }
      SceneSignals s;
      Result<SceneAnalysis> a = AnalyzeFrame(frame, options, &s);
      if (!a.ok() || s.featureless) {
        ++skip;
        continue;
      }
      out.push_back({WeatherFeatures(s), ClassOfWeather(*lf.weather), weight,
                     source + (copy > 0 ? ":jittered" : "")});
    }
  }
  if (skipped) *skipped += skip;
  return out;
}

}  // namespace scadas::vision
