#include "lane_markings.hpp"

#include <algorithm>
#include <cmath>
#include <opencv2/imgproc.hpp>
#include <utility>
#include <vector>

namespace scadas::vision {

LaneResult FindLaneMarkings(const cv::Mat& gray, double horizon_guess) {
  LaneResult out;
  const int W = gray.cols, H = gray.rows;
  int top = std::clamp(static_cast<int>(horizon_guess + 0.06 * H), 0, H - 8);
  cv::Mat roi = gray.rowRange(top, H);
  cv::Scalar mean, stddev;
  cv::meanStdDev(roi, mean, stddev);
  // Stretch the contrast so that faint (foggy) markings still give edges;
  // the floor on the spread stops noise in flat frames from being amplified.
  double alpha = std::clamp(45.0 / std::max(stddev[0], 4.0), 0.5, 4.0);
  cv::Mat stretched;
  roi.convertTo(stretched, CV_8U, alpha, 128 - alpha * mean[0]);
  cv::Mat edges;
  cv::Canny(stretched, edges, 60, 150);
  std::vector<cv::Vec4i> segs;
  cv::HoughLinesP(edges, segs, 1, CV_PI / 180, 18, 0.06 * W, 5);

  struct Line {
    double xb, angle, len, slope;  // x at the bottom row; angle in degrees; dx/dy
    double x0, y0;                 // a point on it (full-image coordinates)
  };
  std::vector<Line> kept;
  for (const cv::Vec4i& s : segs) {
    double x1 = s[0], y1 = s[1] + top, x2 = s[2], y2 = s[3] + top;
    double dx = x2 - x1, dy = y2 - y1;
    if (std::abs(dy) < 1) continue;
    double angle = std::atan2(std::abs(dy), std::abs(dx)) * 180 / CV_PI;
    if (angle < 20 || angle > 80) continue;
    // Brighter than the road on both sides at several points along it.
    int bright = 0;
    for (int k = 0; k < 5; ++k) {
      double t = (k + 0.5) / 5;
      int x = static_cast<int>(std::lround(x1 + t * dx));
      int y = static_cast<int>(std::lround(y1 + t * dy)) - top;
      if (x < 8 || x >= W - 8 || y < 0 || y >= stretched.rows) continue;
      const uchar* row = stretched.ptr<uchar>(y);
      int centre = *std::max_element(row + x - 2, row + x + 3);
      int side = std::min(row[x - 7], row[x + 7]);
      if (centre - side > 14) ++bright;
    }
    if (bright < 3) continue;
    double slope = dx / dy;
    kept.push_back({x1 + (H - 1 - y1) * slope, angle, std::hypot(dx, dy), slope, x1, y1});
  }
  // Group segments of the same marking line (same angle, same bottom x).
  std::vector<std::vector<Line>> groups;
  for (const Line& l : kept) {
    bool placed = false;
    for (auto& g : groups) {
      if (std::abs(g[0].angle - l.angle) < 8 && std::abs(g[0].xb - l.xb) < 0.08 * W &&
          (g[0].slope > 0) == (l.slope > 0)) {
        g.push_back(l);
        placed = true;
        break;
      }
    }
    if (!placed) groups.push_back({l});
  }
  const Line* best_left = nullptr;  // x decreases downwards: left of the ego
  const Line* best_right = nullptr;
  double left_len = 0, right_len = 0;
  for (const auto& g : groups) {
    double len = 0;
    const Line* longest = &g[0];
    for (const Line& l : g) {
      len += l.len;
      if (l.len > longest->len) longest = &l;
    }
    if (len < 0.08 * H) continue;
    ++out.marking_lines;
    if (longest->slope < 0 && len > left_len) {
      left_len = len;
      best_left = longest;
    } else if (longest->slope > 0 && len > right_len) {
      right_len = len;
      best_right = longest;
    }
  }
  if (best_left && best_right) {
    // x = x0 + (y - y0) * slope for both; solve for y.
    double ds = best_left->slope - best_right->slope;
    if (std::abs(ds) > 1e-3) {
      double y = (best_right->x0 - best_left->x0 + best_left->y0 * best_left->slope -
                  best_right->y0 * best_right->slope) /
                 ds;
      out.vanishing_row = y;
    }
  }
  return out;
}

LaneCount CountLanes(const cv::Mat& gray, const cv::Mat& bgr, const Camera& cam, double beta) {
  LaneCount out;
  const int W = gray.cols, H = gray.rows;
  std::vector<std::pair<double, bool>> lats;  // lateral m, yellow
  for (double d = 6; d <= 30; d += 1) {
    const int y = static_cast<int>(std::lround(cam.horizon + cam.f_px * cam.height_m / d));
    if (y >= static_cast<int>(0.95 * H) || y <= cam.horizon) continue;
    const double ppm = cam.PxPerMetre(y);
    const int w = std::max(3, static_cast<int>(0.6 * ppm));
    const double t = std::exp(-beta * d);
    // Two profiles: luminance (white and yellow lines) and yellowness
    // (a yellow line beside a bright barrier or curb has no luminance peak).
    const uchar* p = gray.ptr<uchar>(y);
    const cv::Vec3b* c = bgr.ptr<cv::Vec3b>(y);
    std::vector<uchar> luma(p, p + W), yellowness(W);
    for (int x = 0; x < W; ++x) {
      yellowness[x] = cv::saturate_cast<uchar>((c[x][1] + c[x][2]) / 2.0 - c[x][0]);
    }
    for (int channel = 0; channel < 2; ++channel) {
      const std::vector<uchar>& row = channel == 0 ? luma : yellowness;
      std::vector<uchar> sorted = row;
      std::nth_element(sorted.begin(), sorted.begin() + W * 99 / 100, sorted.end());
      const int p99 = sorted[W * 99 / 100];
      std::nth_element(sorted.begin(), sorted.begin() + W / 2, sorted.begin() + W * 99 / 100);
      const int p50 = sorted[W / 2];
      // Markings are the brightest things on a road row: rain streaks and
      // texture stay well below their contrast.
      const double thr = std::max(channel == 0 ? 12.0 : 25.0 * t + 8, 0.35 * (p99 - p50));
      std::vector<int> prefix(W + 1, 0);  // prefix[i] = sum of row[0..i)
      for (int x = 0; x < W; ++x) prefix[x + 1] = prefix[x] + row[x];
      int run_start = -1;
      for (int x = 2 * w; x <= W - 2 * w; ++x) {
        bool peak = false;
        if (x < W - 2 * w) {
          // Mean of row[x-2w+1 .. x-w] and of row[x+w .. x+2w-1].
          const int left = prefix[x - w + 1] - prefix[x - 2 * w + 1];
          const int right = prefix[x + 2 * w] - prefix[x + w];
          peak = row[x] - static_cast<double>(std::max(left, right)) / w > thr;
        }
        if (peak && run_start < 0) run_start = x;
        if (!peak && run_start >= 0) {
          const double width_m = (x - run_start) / ppm;
          if (width_m >= 0.05 && width_m <= 0.5) {
            const int xc = (run_start + x - 1) / 2;
            const bool yellow = yellowness[xc] > std::max(25.0, 60 * t);
            // A yellow line found in both profiles is counted once.
            const double lat = (xc - W / 2.0) / ppm;
            if (channel == 0 || !yellow ||
                std::none_of(lats.end() - std::min<size_t>(lats.size(), 8), lats.end(),
                             [lat](const auto& l) { return std::abs(l.first - lat) < 0.3; })) {
              lats.emplace_back(lat, yellow);
            }
          }
          run_start = -1;
        }
      }
    }
  }
  std::sort(lats.begin(), lats.end());
  std::vector<double> marks;  // cluster centres with enough support
  std::vector<bool> yellow;
  for (size_t i = 0; i < lats.size();) {
    size_t j = i;
    double sum = 0;
    int yellows = 0;
    while (j < lats.size() && lats[j].first - lats[i].first < 0.6) {
      yellows += lats[j].second;
      sum += lats[j++].first;
    }
    const int n = static_cast<int>(j - i);
    if (n >= 3) {
      marks.push_back(sum / n);
      yellow.push_back(2 * yellows > n);
    }
    i = j;
  }
  out.markings = static_cast<int>(marks.size());
  if (marks.empty()) return out;
  // The chain of lane-wide gaps that contains the ego (lateral 0).
  int ego = -1;
  for (size_t i = 0; i + 1 < marks.size(); ++i) {
    if (marks[i] <= 0 && marks[i + 1] >= 0) ego = static_cast<int>(i);
  }
  auto lane_gap = [](double g) { return g >= 2.5 && g <= 4.6; };
  if (ego < 0 || !lane_gap(marks[ego + 1] - marks[ego])) {
    out.lanes = 1;
    return out;
  }
  // A yellow line bounds our direction on the left (centre line, or the
  // left edge of a carriageway).
  int lanes = 1;
  for (int i = ego - 1; i >= 0 && !yellow[i + 1] && lane_gap(marks[i + 1] - marks[i]); --i) {
    ++lanes;
  }
  for (size_t i = ego + 2; i < marks.size() && lane_gap(marks[i] - marks[i - 1]); ++i) ++lanes;
  out.lanes = lanes;
  return out;
}

}  // namespace scadas::vision
