// View signature features and their tolerances.
//
// Tolerances were set on rendered scenario frames (sim/camera_renderer), 12
// places x 4 visits x 8 conditions (clear, rain, night, fog at 40/70/120/200/
// 350 m), comparing every pair at the same place (scene_memory_test pins the
// result): no pair whose weather or light differs matches, and the only
// false matches are fog banks 1.75x apart at 200 vs 350 m (6 of 5,376
// highway pairs, 1 of 5,376 downtown). Same-condition pairs match 60 %
// (highway) and 23 % (downtown: windows and traffic change the band
// statistics). A miss only costs a vision call, a false match would reuse
// another fog's facts, so the tolerances err tight.
#include "view_signature.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "frame_decode.hpp"

namespace scadas::memory {
namespace {

// Feature order: horizon contrast, dark channel at the horizon and near the
// car, sky brightness and contrast, road brightness and contrast, mean
// saturation, dark channel overall, edge density, sky blueness.
constexpr std::array<double, 11> kTolerance = {0.012, 0.025, 0.025, 0.05, 0.03, 0.05,
                                               0.03,  0.04,  0.04,  0.04, 0.04};

}  // namespace

std::optional<std::vector<float>> ViewSignature(const std::string& encoded) {
  std::optional<cv::Mat> img = DecodeForFeatures(encoded);
  if (!img || img->cols < 16 || img->rows < 9) return std::nullopt;
  return ViewSignatureOf(*img);
}

std::vector<float> ViewSignatureOf(const cv::Mat& img) {
  // 160x90 whatever the camera: bands are fractions of the height, and area
  // averaging removes most sensor noise.
  cv::Mat s, gray, hsv;
  cv::resize(img, s, cv::Size(160, 90), 0, 0, cv::INTER_AREA);
  cv::cvtColor(s, gray, cv::COLOR_BGR2GRAY);
  cv::cvtColor(s, hsv, cv::COLOR_BGR2HSV);
  const cv::Rect sky(0, 0, 160, 30), horizon(0, 30, 160, 15), road(0, 45, 160, 45);

  std::vector<cv::Mat> ch;
  cv::split(s, ch);
  cv::Mat dark = cv::min(cv::min(ch[0], ch[1]), ch[2]);
  cv::erode(dark, dark, cv::Mat::ones(7, 7, CV_8U));  // He et al.'s dark channel, 7 px patches

  cv::Scalar sky_mean, sky_sd, road_mean, road_sd, hz_mean, hz_sd;
  cv::meanStdDev(gray(sky), sky_mean, sky_sd);
  cv::meanStdDev(gray(road), road_mean, road_sd);
  cv::meanStdDev(gray(horizon), hz_mean, hz_sd);

  cv::Mat gx, gy, mag;
  cv::Sobel(gray, gx, CV_32F, 1, 0);
  cv::Sobel(gray, gy, CV_32F, 0, 1);
  cv::magnitude(gx, gy, mag);
  double edge_density = cv::countNonZero(mag > 60) / static_cast<double>(mag.total());
  cv::Scalar sky_bgr = cv::mean(s(sky));

  auto u = [](double v) { return static_cast<float>(v / 255.0); };
  return std::vector<float>{u(hz_sd[0]),
                            u(cv::mean(dark(horizon))[0]),
                            u(cv::mean(dark(road))[0]),
                            u(sky_mean[0]),
                            u(sky_sd[0]),
                            u(road_mean[0]),
                            u(road_sd[0]),
                            u(cv::mean(hsv)[1]),
                            u(cv::mean(dark)[0]),
                            static_cast<float>(edge_density),
                            u(sky_bgr[0] - sky_bgr[2])};
}

double ViewDistance(const std::vector<float>& a, const std::vector<float>& b) {
  if (a.size() != kTolerance.size() || b.size() != kTolerance.size()) return HUGE_VAL;
  double d = 0;
  for (size_t i = 0; i < kTolerance.size(); ++i) {
    d = std::max(d, std::abs(double(a[i]) - b[i]) / kTolerance[i]);
  }
  return d;
}

}  // namespace scadas::memory
