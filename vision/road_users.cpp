#include "road_users.hpp"

#include <algorithm>
#include <cmath>
#include <opencv2/imgproc.hpp>
#include <opencv2/objdetect.hpp>
#include <vector>

#include "haze_fit.hpp"
#include "image_stats.hpp"

namespace scadas::vision {
namespace {

constexpr double kCarWidthM = 1.8;

cv::HOGDescriptor& PeopleDetector() {
  thread_local cv::HOGDescriptor hog = [] {
    cv::HOGDescriptor h;
    h.setSVMDetector(cv::HOGDescriptor::getDefaultPeopleDetector());
    h.nlevels = 1;
    return h;
  }();
  return hog;
}

}  // namespace

VehicleCount CountVehicles(const cv::Mat& gray, const Camera& cam, double airlight,
                           double max_distance_m, double max_lateral_m) {
  VehicleCount out;
  const int W = gray.cols, H = gray.rows;
  const int y_top = static_cast<int>(std::ceil(cam.horizon)) + 1;
  const int ref_y0 = static_cast<int>(0.82 * H), ref_y1 = static_cast<int>(0.92 * H);
  if (ref_y0 <= y_top + 4) return out;
  cv::Mat ref = gray(cv::Range(ref_y0, ref_y1),
                     cv::Range(static_cast<int>(0.42 * W), static_cast<int>(0.58 * W)));
  const double road = Percentile8(ref, 0.5);
  out.road_luma = road / 255;
  cv::Mat mask = cv::Mat::zeros(H - y_top, W, CV_8U);
  // The road profile: the ego lane's median per row, fitted robustly
  // (vehicles in the lane are outliers) with the airlight model.
  std::vector<uchar> band;
  std::vector<double> ds, ls;
  for (int y = y_top; y < H; ++y) {
    const double d = cam.Distance(y);
    if (d > max_distance_m) continue;
    const double ppm = cam.PxPerMetre(y);
    const int xa = std::max(0, static_cast<int>(W / 2.0 - 1.2 * ppm));
    const int xb = std::min(W, static_cast<int>(W / 2.0 + 1.2 * ppm) + 1);
    if (xb - xa < 4) continue;
    const uchar* p = gray.ptr<uchar>(y);
    band.assign(p + xa, p + xb);
    std::nth_element(band.begin(), band.begin() + band.size() / 2, band.end());
    ds.push_back(d);
    ls.push_back(std::log(std::max(1.0, airlight - band[band.size() / 2])));
  }
  const HazeFit profile = FitLine(ds, ls);
  if (profile.rows < 6) return out;
  for (int y = y_top; y < H; ++y) {
    const double d = cam.Distance(y);
    if (d > max_distance_m) continue;
    const double gap = std::exp(profile.intercept - profile.beta * d);  // A - road(y)
    const double row_ref = airlight - gap;
    // How much of the near contrast survives here.
    const double t = std::clamp(gap / std::max(1.0, airlight - road), 0.0, 1.0);
    if (t < 0.05) continue;
    const double thr = std::max(5.0, 0.35 * road * t);
    const uchar* p = gray.ptr<uchar>(y);
    uchar* m = mask.ptr<uchar>(y - y_top);
    for (int x = 0; x < W; ++x) m[x] = p[x] < row_ref - thr ? 255 : 0;
  }
  cv::Mat labels, stats, centroids;
  const int n = cv::connectedComponentsWithStats(mask, labels, stats, centroids, 8, CV_32S);
  struct Box {
    int x0, x1;
    double bottom, expected;
  };
  std::vector<Box> cands;
  for (int i = 1; i < n; ++i) {
    const int bx = stats.at<int>(i, cv::CC_STAT_LEFT), bw = stats.at<int>(i, cv::CC_STAT_WIDTH);
    const int bh = stats.at<int>(i, cv::CC_STAT_HEIGHT);
    const double bottom = stats.at<int>(i, cv::CC_STAT_TOP) + bh + y_top;
    if (bottom >= 0.97 * H) continue;  // hood, bumper of the ego car
    const double ppm = cam.PxPerMetre(bottom);
    const double expected = kCarWidthM * ppm;
    if (expected < 4) continue;
    const double cx = bx + bw / 2.0;
    if (std::abs(cx - W / 2.0) > max_lateral_m * ppm) continue;
    if (bw < 0.5 * expected || bh > 1.5 * expected || bw > 0.8 * W) continue;
    cands.push_back({bx, bx + bw, bottom, expected});
  }
  std::sort(cands.begin(), cands.end(),
            [](const Box& a, const Box& b) { return a.bottom > b.bottom; });  // near first
  std::vector<Box> kept;
  int vehicles = 0;
  for (const Box& c : cands) {
    bool same = false;
    for (const Box& k : kept) {
      const int overlap = std::min(c.x1, k.x1) - std::max(c.x0, k.x0);
      if (overlap > 0.5 * (c.x1 - c.x0) && c.bottom < k.bottom &&
          c.bottom > k.bottom - 1.6 * k.expected) {
        same = true;
        break;
      }
    }
    if (same) continue;
    kept.push_back(c);
    vehicles += std::max(1, static_cast<int>(std::lround((c.x1 - c.x0) / (1.4 * c.expected))));
  }
  out.blobs = static_cast<int>(kept.size());
  out.vehicles = vehicles;
  return out;
}

int CountPedestrians(const cv::Mat& bgr640, double horizon_frac) {
  const int H = bgr640.rows;
  int yh = static_cast<int>(horizon_frac * H);
  // Rows a person 128 px or taller who stands on the road can cover (the
  // horizon crosses them near head height: the camera is at 1.3 m).
  int y0 = std::clamp(yh - 40, 0, H), y1 = std::clamp(yh + 136, 0, H);
  if (y1 - y0 < 128 || bgr640.cols < 64) return 0;
  cv::Mat roi;
  cv::cvtColor(bgr640.rowRange(y0, y1), roi, cv::COLOR_BGR2GRAY);
  std::vector<cv::Rect> found;
  std::vector<double> weights;
  PeopleDetector().detectMultiScale(roi, found, weights, 0.5, cv::Size(8, 8), cv::Size(0, 0), 1.05,
                                    2.0);
  int n = 0;
  for (size_t i = 0; i < found.size(); ++i) {
    if (found[i].y + found[i].height + y0 > yh) ++n;  // feet below the horizon
  }
  return n;
}

}  // namespace scadas::vision
