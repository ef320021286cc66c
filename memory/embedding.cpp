// Scene embedding: structured facts first, the camera's look second.
//
// Weights are on each group's norm. Weather carries the most (2.0) because a
// change of weather is what must never look like a revisit; traffic the
// least (0.5) because it changes from one pass to the next. With a frame, the
// facts hold 60 % of the squared norm and the image 40 %.
#include "embedding.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <numeric>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "frame_decode.hpp"
#include "scadas/memory/scene_memory.hpp"

namespace scadas {
namespace memory {
namespace {

constexpr int kRoadDim = 3, kWeatherDim = 4, kLightDim = 3, kTrafficDim = 4, kVisDim = 2;
constexpr int kFactsDim = kRoadDim + kWeatherDim + kLightDim + kTrafficDim + kVisDim;
constexpr double kRoadW = 1.0, kWeatherW = 2.0, kLightW = 1.0, kTrafficW = 0.5, kVisW = 1.0;
constexpr double kFactsShare = 0.6;  // of the squared norm, when there is an image

constexpr int kThumbW = 4, kThumbH = 4;
constexpr int kThumbDim = kThumbW * kThumbH * 3;
constexpr int kHueBins = 8, kValueBins = 4, kHistDim = kHueBins + kValueBins;
constexpr int kEdgeBins = 8;
constexpr int kImageDim = kThumbDim + kHistDim + kEdgeBins;
// Shares of the image part's squared norm.
constexpr double kThumbShare = 0.5, kHistShare = 0.3, kEdgeShare = 0.2;

// The orientation (not direction) bin of a gradient, as the first version
// computed it: min(7, int((atan2f(ey, ex) mod pi) / pi * 8)), but by slopes,
// without atan2 (a sixth of the descriptor's time). ex and ey are Sobel sums
// of 8-bit pixels, whole numbers within +-1020; on every such pair, -0 too,
// this gives the same bin as atan2f, including its rounding on the exact
// edges (ey = 0, +-ex; ex = 0), which bins a downward gradient differently
// from an upward one.
int OrientationBin(float fx, float fy) {
  static_assert(kEdgeBins == 8);
  constexpr double kTan1 = 0.41421356237309503;  // tan(pi / 8)
  constexpr double kTan3 = 2.4142135623730949;   // tan(3 pi / 8)
  double ex = fx, ey = fy;
  if (std::signbit(ey)) {
    if (ey == 0) return 0;
    ex = -ex;  // the opposite direction, same orientation
    ey = -ey;
    if (ex > 0) {
      if (ey < kTan1 * ex) return 0;
      if (ey <= ex) return 1;
      if (ey < kTan3 * ex) return 2;
      return 3;
    }
    const double nx = -ex;
    if (nx == 0) return 3;
    if (ey > kTan3 * nx) return 4;
    if (ey >= nx) return 5;
    if (ey > kTan1 * nx) return 6;
    return 7;
  }
  if (ex > 0) {
    if (ey < kTan1 * ex) return 0;
    if (ey < ex) return 1;
    if (ey < kTan3 * ex) return 2;
    return 3;
  }
  const double nx = -ex;
  if (ey > kTan3 * nx) return 4;
  if (ey > nx) return 5;
  if (ey > kTan1 * nx) return 6;
  return 7;
}

void Normalize(float* v, int n, double target_norm) {
  double s = 0;
  for (int i = 0; i < n; ++i) s += double(v[i]) * v[i];
  if (s <= 0) return;
  double f = target_norm / std::sqrt(s);
  for (int i = 0; i < n; ++i) v[i] = static_cast<float>(v[i] * f);
}

}  // namespace

int FactsDim() { return kFactsDim; }
int ImageDescriptorDim() { return kImageDim; }

std::optional<std::vector<float>> ImageDescriptor(const std::string& encoded) {
  std::optional<cv::Mat> img = DecodeForFeatures(encoded);
  if (!img || img->cols < 8 || img->rows < 4) return std::nullopt;
  return ImageDescriptorOf(*img);
}

std::vector<float> ImageDescriptorOf(const cv::Mat& img) {
  // Work on a small copy: area averaging removes most sensor noise.
  cv::Mat small;
  cv::resize(img, small, cv::Size(160, 120), 0, 0, cv::INTER_AREA);
  std::vector<float> d(kImageDim, 0.0f);

  cv::Mat thumb;
  cv::resize(small, thumb, cv::Size(kThumbW, kThumbH), 0, 0, cv::INTER_AREA);
  int k = 0;
  for (int y = 0; y < kThumbH; ++y) {
    for (int x = 0; x < kThumbW; ++x) {
      const cv::Vec3b& p = thumb.at<cv::Vec3b>(y, x);
      // Centred on mid-grey so bright fog and a dark night point apart.
      for (int c = 0; c < 3; ++c) d[k++] = static_cast<float>(p[c] / 255.0 - 0.5);
    }
  }

  cv::Mat hsv;
  cv::cvtColor(small, hsv, cv::COLOR_BGR2HSV);
  float* hist = d.data() + kThumbDim;
  for (int y = 0; y < hsv.rows; ++y) {
    for (int x = 0; x < hsv.cols; ++x) {
      const cv::Vec3b& p = hsv.at<cv::Vec3b>(y, x);
      int hb = std::min(kHueBins - 1, p[0] * kHueBins / 180);
      hist[hb] += p[1] / 255.0f;  // hue counts as much as it is saturated
      hist[kHueBins + std::min(kValueBins - 1, p[2] * kValueBins / 256)] += 1.0f;
    }
  }

  cv::Mat gray, gx, gy;
  cv::cvtColor(small, gray, cv::COLOR_BGR2GRAY);
  cv::GaussianBlur(gray, gray, cv::Size(3, 3), 0);
  cv::Sobel(gray, gx, CV_32F, 1, 0);
  cv::Sobel(gray, gy, CV_32F, 0, 1);
  float* edges = hist + kHistDim;
  for (int y = 0; y < gx.rows; ++y) {
    for (int x = 0; x < gx.cols; ++x) {
      float ex = gx.at<float>(y, x), ey = gy.at<float>(y, x);
      // Below a magnitude of 20 it is noise, not structure (ex and ey are
      // whole numbers: the squared test is the same and skips the root).
      if (ex * ex + ey * ey < 400) continue;
      edges[OrientationBin(ex, ey)] += std::sqrt(ex * ex + ey * ey);
    }
  }
  Normalize(d.data(), kThumbDim, std::sqrt(kThumbShare));
  Normalize(hist, kHistDim, std::sqrt(kHistShare));
  Normalize(edges, kEdgeBins, std::sqrt(kEdgeShare));
  return d;
}

std::vector<float> Combine(const SceneFacts& f, const std::optional<std::vector<float>>& image) {
  std::vector<float> v(kFactsDim + kImageDim, 0.0f);
  int off = 0;
  auto one_hot = [&](int index, int dim, double w) {
    if (index > 0 && index < dim) v[off + index] = static_cast<float>(w);  // 0 = unknown: all zero
    off += dim;
  };
  one_hot(static_cast<int>(f.road_type), kRoadDim, kRoadW);
  one_hot(static_cast<int>(f.weather), kWeatherDim, kWeatherW);
  one_hot(static_cast<int>(f.light), kLightDim, kLightW);
  one_hot(static_cast<int>(f.traffic), kTrafficDim, kTrafficW);
  if (f.visibility_m && *f.visibility_m > 0) {
    // Log scale 10 m .. 10 km onto a quarter circle: a factor 1.5 moves the
    // point by 0.09 rad (cosine 0.996).
    double t =
        std::clamp(std::log10(*f.visibility_m / 10.0) / 3.0, 0.0, 1.0) * std::numbers::pi / 2;
    v[off] = static_cast<float>(kVisW * std::cos(t));
    v[off + 1] = static_cast<float>(kVisW * std::sin(t));
  }
  bool has_image = image && static_cast<int>(image->size()) == kImageDim;
  Normalize(v.data(), kFactsDim, has_image ? std::sqrt(kFactsShare) : 1.0);
  if (has_image) {
    std::copy(image->begin(), image->end(), v.begin() + kFactsDim);
    Normalize(v.data() + kFactsDim, kImageDim, std::sqrt(1 - kFactsShare));
  }
  return v;
}

}  // namespace memory

int EmbeddingDim() { return memory::kFactsDim + memory::kImageDim; }

std::vector<float> EmbedScene(const SceneFacts& facts, const std::optional<std::string>& frame) {
  std::optional<std::vector<float>> image;
  if (frame) image = memory::ImageDescriptor(*frame);
  return memory::Combine(facts, image);
}

double Similarity(const std::vector<float>& a, const std::vector<float>& b) {
  if (a.size() != b.size() || static_cast<int>(a.size()) != EmbeddingDim()) return 0;
  return memory::SimilarityOf(a.data(), b.data());
}

namespace memory {

double SimilarityOf(const float* a, const float* b) {
  const int fd = FactsDim();
  const int n = EmbeddingDim();
  double ff = 0, fa = 0, fb = 0, ii = 0, ia = 0, ib = 0;
  for (int i = 0; i < fd; ++i) {
    ff += double(a[i]) * b[i];
    fa += double(a[i]) * a[i];
    fb += double(b[i]) * b[i];
  }
  for (int i = fd; i < n; ++i) {
    ii += double(a[i]) * b[i];
    ia += double(a[i]) * a[i];
    ib += double(b[i]) * b[i];
  }
  if (ia > 0 && ib > 0) return ff + ii;  // both unit vectors
  // One side has no frame: compare what both have, the facts.
  if (fa <= 0 || fb <= 0) return 0;
  return ff / std::sqrt(fa * fb);
}

}  // namespace memory
}  // namespace scadas
