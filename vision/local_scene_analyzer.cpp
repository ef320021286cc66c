// The local scene analyser. Everything runs on a 320 px wide copy of the
// frame except the HOG people detector, which needs the 640 px one.
#include "scadas/vision/local_scene_analyzer.hpp"

#include <malloc.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <ctime>
#include <numeric>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <opencv2/objdetect.hpp>
#include <vector>

#include "image_decode.hpp"
#include "scadas/vision/weather_model.hpp"

namespace scadas {
namespace {

using vision::DecodedImage;
using vision::DecodeFrame;

constexpr int kWorkWidth = 320;
constexpr int kHogWidth = 640;
constexpr double kCarWidthM = 1.8;
constexpr double kLaneWidthM = 3.5;

// CPU time of the process (all threads, OpenCV's included): unlike wall
// time it does not count the waits when other processes share the cores.
double ProcessCpuMs() {
  timespec ts{};
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &ts);
  return ts.tv_sec * 1e3 + ts.tv_nsec / 1e6;
}

double Now() {
  using namespace std::chrono;
  return duration<double, std::milli>(steady_clock::now().time_since_epoch()).count();
}

// Percentile of an 8-bit image (or mask region) through its histogram.
int Percentile8(const cv::Mat& img, double q, const cv::Mat& mask = cv::Mat()) {
  int hist[256] = {0};
  int n = 0;
  for (int y = 0; y < img.rows; ++y) {
    const uchar* p = img.ptr<uchar>(y);
    const uchar* m = mask.empty() ? nullptr : mask.ptr<uchar>(y);
    for (int x = 0; x < img.cols; ++x) {
      if (m && !m[x]) continue;
      ++hist[p[x]];
      ++n;
    }
  }
  if (n == 0) return 0;
  int target = static_cast<int>(q * (n - 1));
  int acc = 0;
  for (int v = 0; v < 256; ++v) {
    acc += hist[v];
    if (acc > target) return v;
  }
  return 255;
}

// Camera model: a flat road seen from `height_m` with focal `f_px`; row y
// below the horizon row yh is at distance h*f/(y-yh).
struct Camera {
  double height_m = 1.4;
  double f_px = 277;  // at kWorkWidth
  double horizon = 90;
  double Distance(double y) const { return y > horizon ? height_m * f_px / (y - horizon) : 1e9; }
  // Pixels per metre, across the image, at a road row.
  double PxPerMetre(double y) const { return y > horizon ? (y - horizon) / height_m : 0; }
};

struct LaneResult {
  int marking_lines = 0;
  std::optional<double> vanishing_row;
};

// Lane markings: bright, thin, slanted lines below the horizon.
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

struct HazeFit {
  double beta = 0;
  int rows = 0;          // rows behind the chosen fit
  double range_m = 0;    // distance range those rows cover
  double intercept = 0;  // ln(A - J) at d = 0
};

// Least squares of l = a + slope * d over the points, one pass of outlier
// rejection (markings, streaks crossing a strip).
HazeFit FitLine(const std::vector<double>& ds, const std::vector<double>& ls) {
  HazeFit fit;
  auto regress = [&](const std::vector<int>& idx, double* slope, double* icpt) {
    double n = static_cast<double>(idx.size()), sx = 0, sy = 0, sxx = 0, sxy = 0;
    for (int i : idx) {
      sx += ds[i];
      sy += ls[i];
      sxx += ds[i] * ds[i];
      sxy += ds[i] * ls[i];
    }
    double den = n * sxx - sx * sx;
    if (n < 6 || std::abs(den) < 1e-9) return false;
    *slope = (n * sxy - sx * sy) / den;
    *icpt = (sy - *slope * sx) / n;
    return true;
  };
  std::vector<int> idx(ds.size());
  std::iota(idx.begin(), idx.end(), 0);
  double slope = 0, icpt = 0;
  if (!regress(idx, &slope, &icpt)) return fit;
  std::vector<double> res;
  for (int i : idx) res.push_back(std::abs(ls[i] - (icpt + slope * ds[i])));
  std::vector<double> sorted = res;
  std::nth_element(sorted.begin(), sorted.begin() + sorted.size() / 2, sorted.end());
  double mad = std::max(sorted[sorted.size() / 2], 0.02);
  std::vector<int> inliers;
  double dmin = 1e9, dmax = 0;
  for (size_t i = 0; i < idx.size(); ++i) {
    if (res[i] <= 2.5 * mad) {
      inliers.push_back(idx[i]);
      dmin = std::min(dmin, ds[idx[i]]);
      dmax = std::max(dmax, ds[idx[i]]);
    }
  }
  if (!regress(inliers, &slope, &icpt)) return fit;
  fit.beta = std::max(0.0, -slope);
  fit.intercept = icpt;
  fit.rows = static_cast<int>(inliers.size());
  fit.range_m = dmax - dmin;
  return fit;
}

// Koschmieder along the ground: in a strip of constant lateral position the
// minimum colour channel of row y rises towards the airlight A as the ground
// recedes, m = A - (A - J) exp(-beta d(y)); a line through ln(A - m)
// against d gives -beta. Strips follow the lanes ahead (and the ground
// beside the road); a strip stops where something stands on it (a sudden
// darkening: a vehicle's shadow or body), and the strips that see farthest
// decide.
HazeFit FitHaze(const cv::Mat& min_rgb, double airlight, const Camera& cam) {
  const int W = min_rgb.cols, H = min_rgb.rows;
  const double cx = W / 2.0;
  static constexpr double kStripCentres[] = {-7.0, -3.5, 0.0, 3.5, 7.0};
  constexpr double kHalfWidthM = 1.0;
  const int y_to = static_cast<int>(0.96 * H);  // skip the bottom: hoods, bumpers
  std::vector<HazeFit> fits;
  std::vector<uchar> vals;
  for (double lat : kStripCentres) {
    std::vector<double> ds, ls;
    double smooth = 0;
    for (int y = y_to - 1; y > cam.horizon + 1; --y) {  // near to far
      double d = cam.Distance(y);
      if (d < 3) continue;
      if (d > 150) break;
      double ppm = cam.PxPerMetre(y);
      int xa = static_cast<int>(std::floor(cx + (lat - kHalfWidthM) * ppm));
      int xb = static_cast<int>(std::ceil(cx + (lat + kHalfWidthM) * ppm));
      if (xb <= 0 || xa >= W) continue;  // not in view at this row yet
      xa = std::max(xa, 0);
      xb = std::min(xb, W);
      if (xb - xa < 2) continue;
      const uchar* p = min_rgb.ptr<uchar>(y);
      vals.assign(p + xa, p + xb);
      std::nth_element(vals.begin(), vals.begin() + vals.size() / 2, vals.end());
      double gap = airlight - vals[vals.size() / 2];
      if (gap < 2) break;  // merged with the airlight: nothing more to see
      double l = std::log(gap);
      if (!ds.empty() && l > smooth + 0.35) break;  // something stands here
      smooth = ds.empty() ? l : 0.7 * smooth + 0.3 * l;
      ds.push_back(d);
      ls.push_back(l);
    }
    HazeFit f = FitLine(ds, ls);
    if (f.rows >= 6 && f.range_m >= 8) fits.push_back(f);
  }
  if (fits.empty()) return {};
  // Anything standing on a strip (a vehicle, the barrier) flattens its
  // profile and lowers its beta; the steepest clean strip is the ground.
  // A single steep strip can be noise (a marking ending, a streak): with
  // three or more strips, the second steepest.
  std::sort(fits.begin(), fits.end(),
            [](const HazeFit& a, const HazeFit& b) { return a.beta > b.beta; });
  HazeFit out = fits.size() >= 3 ? fits[1] : fits[0];
  return out;
}

// Vehicles: the dark band a vehicle casts on the road (its shadow, bumper
// and rear window), found against what the road itself would look like at
// that row: the near road surface J fading into the airlight A as
// A - (A - J) exp(-beta d). Candidates must be as wide as a vehicle at their
// row; a candidate right above an accepted one is the same vehicle (its
// rear window).
int CountVehicles(const cv::Mat& gray, const Camera& cam, double airlight, double max_distance_m,
                  double max_lateral_m, int* blobs_out, double* road_luma) {
  const int W = gray.cols, H = gray.rows;
  *blobs_out = 0;
  const int y_top = static_cast<int>(std::ceil(cam.horizon)) + 1;
  const int ref_y0 = static_cast<int>(0.82 * H), ref_y1 = static_cast<int>(0.92 * H);
  if (ref_y0 <= y_top + 4) return 0;
  cv::Mat ref = gray(cv::Range(ref_y0, ref_y1),
                     cv::Range(static_cast<int>(0.42 * W), static_cast<int>(0.58 * W)));
  const double road = Percentile8(ref, 0.5);
  *road_luma = road / 255;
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
  if (profile.rows < 6) return 0;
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
    const double expected = 1.8 * ppm;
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
  *blobs_out = static_cast<int>(kept.size());
  return vehicles;
}

// Lane markings across the road: bright narrow peaks on rows 6..30 m ahead,
// placed in metres from the camera axis; a marking is a lateral position
// seen on several rows. Lanes are the marking-to-marking gaps of lane width
// in the chain around the ego (a double line counts once).
struct LaneCount {
  int markings = 0;
  int lanes = 0;
};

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

cv::HOGDescriptor& PeopleDetector() {
  thread_local cv::HOGDescriptor hog = [] {
    cv::HOGDescriptor h;
    h.setSVMDetector(cv::HOGDescriptor::getDefaultPeopleDetector());
    h.nlevels = 1;
    return h;
  }();
  return hog;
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

}  // namespace

Result<SceneAnalysis> AnalyzeFrame(const std::string& image,
                                   const LocalSceneAnalyzerOptions& options, SceneSignals* s) {
  const double t0 = Now();
  Result<DecodedImage> dec = DecodeFrame(image, kHogWidth, kMinSide);
  if (!dec.ok()) return dec.status();
  *s = SceneSignals{};
  s->width = dec->source_width;
  s->height = dec->source_height;
  s->truncated = dec->header.truncated;
  const cv::Mat& src = dec->bgr;
  const double aspect = static_cast<double>(src.rows) / src.cols;
  if (aspect < 0.2 || aspect > 2.0) {
    return Status::InvalidArgument("image is " + std::to_string(src.cols) + "x" +
                                   std::to_string(src.rows) +
                                   "; its aspect ratio is not a camera frame's");
  }
  const int W = kWorkWidth, H = std::max(kMinSide, static_cast<int>(std::lround(W * aspect)));
  cv::Mat bgr;
  cv::resize(src, bgr, cv::Size(W, H), 0, 0, src.cols > W ? cv::INTER_AREA : cv::INTER_LINEAR);

  // Global photometry.
  cv::Mat gray, hsv;
  cv::cvtColor(bgr, gray, cv::COLOR_BGR2GRAY);
  cv::cvtColor(bgr, hsv, cv::COLOR_BGR2HSV);
  cv::Scalar mean, stddev;
  cv::meanStdDev(gray, mean, stddev);
  s->mean_luma = mean[0];
  s->contrast = stddev[0] / 255;
  s->saturation = cv::mean(hsv)[1] / 255;

  // Dark channel (He et al.): per-pixel minimum over colour, then over a patch.
  std::vector<cv::Mat> ch;
  cv::split(bgr, ch);
  cv::Mat min_rgb = cv::min(cv::min(ch[0], ch[1]), ch[2]);
  cv::Mat dark;
  cv::erode(min_rgb, dark, cv::getStructuringElement(cv::MORPH_RECT, cv::Size(7, 7)));
  s->dark_channel = cv::mean(dark)[0] / 255;
  const double airlight = std::max(1, Percentile8(dark, 0.995));
  s->airlight = airlight / 255;

  cv::Mat gx, gy, mag;
  cv::Sobel(gray, gx, CV_16S, 1, 0, 3);
  cv::Sobel(gray, gy, CV_16S, 0, 1, 3);
  cv::Mat agx = cv::abs(gx), agy = cv::abs(gy);
  cv::Mat mag16 = agx + agy;
  mag16.convertTo(mag, CV_8U, 0.25);  // 0..255
  s->edge_density = cv::countNonZero(mag > 20) / static_cast<double>(W * H);

  const bool featureless = stddev[0] < 2.0 || (stddev[0] < 6 && s->edge_density < 0.0005);

  // Geometry: horizon from the lane lines when they agree, else the default.
  Camera cam;
  cam.height_m = options.camera_height_m;
  cam.f_px = (W / 2.0) / std::tan(options.horizontal_fov_deg * CV_PI / 360);
  cam.horizon = options.horizon_frac * H;
  LaneResult lanes = FindLaneMarkings(gray, cam.horizon);
  if (lanes.vanishing_row && *lanes.vanishing_row > 0.3 * H && *lanes.vanishing_row < 0.7 * H) {
    cam.horizon = *lanes.vanishing_row;
  }
  s->horizon_frac = cam.horizon / H;
  s->marking_lines = lanes.marking_lines;

  // The fit uses the unfiltered minimum: the patch minimum would shift rows
  // towards the camera and bias beta low near the horizon.
  HazeFit haze = FitHaze(min_rgb, airlight, cam);
  s->haze_beta = haze.beta;

  // Upper region (above the horizon): sky, buildings, rain against the sky.
  const int yh = std::clamp(static_cast<int>(cam.horizon), 8, H - 8);
  {
    cv::Mat up_gx = agx.rowRange(0, yh), up_gy = agy.rowRange(0, yh);
    cv::Mat up_mag = mag.rowRange(0, yh), up_gray = gray.rowRange(0, yh);
    // Contrast-relative threshold so fog does not hide buildings entirely.
    double thr = std::max(6.0, 2.0 * cv::mean(up_mag)[0]);
    cv::Mat vert = (up_gx > 2 * up_gy) & (up_mag > thr);
    double area = static_cast<double>(up_mag.total());
    s->vertical_structure = cv::countNonZero(vert) / area;
    cv::Mat smooth_bright = (up_mag < 4) & (up_gray > mean[0]);
    s->sky_frac = cv::countNonZero(smooth_bright) / area;

    // Rain streaks: thin (< 5 px wide) bright features at least 7 px tall.
    cv::Mat opened, tophat, streaks;
    cv::morphologyEx(up_gray, opened, cv::MORPH_OPEN,
                     cv::getStructuringElement(cv::MORPH_RECT, cv::Size(5, 1)));
    cv::subtract(up_gray, opened, tophat);
    cv::threshold(tophat, streaks, 10, 255, cv::THRESH_BINARY);
    cv::morphologyEx(streaks, streaks, cv::MORPH_OPEN,
                     cv::getStructuringElement(cv::MORPH_RECT, cv::Size(1, 7)));
    s->rain_streaks = cv::countNonZero(streaks) / area;

    // Sides above the horizon against the sky in the middle of the same row:
    // buildings stand out there even in fog (they are near at the edges).
    const int side = W / 4, c0 = 2 * W / 5, c1 = 3 * W / 5;
    double acc = 0;
    int cnt = 0;
    std::vector<uchar> mid;
    for (int y = 0; y < static_cast<int>(0.9 * yh); ++y) {
      const uchar* p = gray.ptr<uchar>(y);
      mid.assign(p + c0, p + c1);
      std::nth_element(mid.begin(), mid.begin() + mid.size() / 2, mid.end());
      const int ref = mid[mid.size() / 2];
      for (int x = 0; x < side; ++x) {
        acc += std::abs(p[x] - ref) + std::abs(p[W - 1 - x] - ref);
        cnt += 2;
      }
    }
    s->side_structure = cnt > 0 ? acc / cnt / 255 : 0;
    s->sky_saturation = cv::mean(hsv.rowRange(0, yh))[1] / 255;
    // Vegetation beside the road (trees, hedges) is structure too, but rural.
    // Only the side regions count (the same ones as the structure cue).
    cv::Mat green;
    cv::inRange(hsv.rowRange(0, yh), cv::Scalar(30, 35, 25), cv::Scalar(90, 255, 255), green);
    const int band = W / 4;
    const double side_px = 2.0 * band * yh;
    s->side_green = (cv::countNonZero(green.colRange(0, band)) +
                     cv::countNonZero(green.colRange(W - band, W))) /
                    side_px;
  }
  // Rain without streaks. A wet road mirrors what stands on it, so its band
  // below the horizon carries vertical runs (|gx| dominates) and looks like the
  // band above flipped; the sky's reflection makes it glare. Water on the
  // glass blurs (little fine detail for the contrast) and overcast flattens
  // the sky.
  {
    const int band = std::max(4, static_cast<int>(0.18 * H));
    const int c0 = W / 4, c1 = 3 * W / 4;
    const int below0 = std::min(H - 1, yh + 2), below1 = std::min(H, below0 + band);
    const int above1 = std::max(1, yh - 1), above0 = std::max(0, above1 - (below1 - below0));
    const int rows = std::min(below1 - below0, above1 - above0);
    if (rows >= 3) {
      cv::Mat road_gx = agx(cv::Range(below0, below0 + rows), cv::Range(c0, c1));
      cv::Mat road_gy = agy(cv::Range(below0, below0 + rows), cv::Range(c0, c1));
      const double sx = cv::sum(road_gx)[0], sy = cv::sum(road_gy)[0];
      s->road_vertical = sx + sy > 0 ? sx / (sx + sy) : 0.5;
      cv::Mat below, above, flipped;
      gray(cv::Range(below0, below0 + rows), cv::Range(c0, c1)).convertTo(below, CV_32F);
      gray(cv::Range(above1 - rows, above1), cv::Range(c0, c1)).convertTo(above, CV_32F);
      cv::flip(above, flipped, 0);
      cv::Scalar mb, sb, ma, sa;
      cv::meanStdDev(below, mb, sb);
      cv::meanStdDev(flipped, ma, sa);
      if (sb[0] > 1 && sa[0] > 1) {
        s->mirror_corr = cv::mean((below - mb[0]).mul(flipped - ma[0]))[0] / (sb[0] * sa[0]);
      }
      const double sky_ref = Percentile8(gray.rowRange(0, std::max(1, yh / 2)), 0.5);
      cv::Mat road = gray(cv::Range(below0, below0 + rows), cv::Range(c0, c1));
      s->road_glare = cv::countNonZero(road > 0.8 * sky_ref) / static_cast<double>(road.total());
    }
    cv::Mat lap;
    cv::Laplacian(gray, lap, CV_16S, 1);
    s->fine_detail = cv::mean(cv::abs(lap))[0] / (stddev[0] + 1);
    cv::Scalar um, us;
    cv::meanStdDev(gray.rowRange(0, yh), um, us);
    s->sky_luma_std = us[0] / 255;
  }
  cv::Mat g640;
  {
    // Rain streaks at 640 px: thin bright lines leaning like the rain. The
    // same count for the mirrored lean measures vertical structure (window
    // edges, poles), which responds to both.
    cv::Mat src_gray;
    cv::cvtColor(src, src_gray, cv::COLOR_BGR2GRAY);
    const int h640 = static_cast<int>(std::lround(kHogWidth * aspect));
    cv::resize(src_gray, g640, cv::Size(kHogWidth, h640), 0, 0, cv::INTER_AREA);
    cv::Mat opened, tophat;
    cv::morphologyEx(g640, opened, cv::MORPH_OPEN,
                     cv::getStructuringElement(cv::MORPH_RECT, cv::Size(5, 1)));
    cv::subtract(g640, opened, tophat);
    auto lean = [](int dir) {
      cv::Mat k = cv::Mat::zeros(11, 3, CV_8U);
      for (int y = 0; y < 11; ++y) {
        int x = std::clamp(1 + static_cast<int>(std::lround(-0.25 * dir * (y - 5))), 0, 2);
        k.at<uchar>(y, x) = 1;
      }
      return k;
    };
    cv::Mat a, b;
    cv::erode(tophat, a, lean(1));
    cv::erode(tophat, b, lean(-1));
    const double area = static_cast<double>(tophat.total());
    s->streaks_slant = cv::countNonZero(a > 4) / area;
    s->streaks_mirror = cv::countNonZero(b > 4) / area;
  }

  // Traffic.

  // --- Decisions ---------------------------------------------------------
  SceneFacts f;
  const double vis_fit = haze.beta > 1e-4 ? 3.912 / haze.beta : 1e5;
  // Night: a dark frame, or a dark top of the frame (night sky, unlit
  // facades) even when lit windows and headlights brighten the rest.
  s->top_luma = Percentile8(gray.rowRange(0, std::max(1, H * 15 / 100)), 0.5);
  f.light =
      s->mean_luma < 50 || (s->top_luma < 66 && s->mean_luma < 80) ? Light::kNight : Light::kDay;

  // The hand-set weather scores of earlier versions, kept as signals for
  // `--signals` (the call is the classifier's, below). Rain: streaks leaning
  // one way, either way (vertical structure leans both ways and cancels out).
  const double streaks = std::abs(s->streaks_slant - s->streaks_mirror);
  s->rain_score = (streaks - 0.006) / 0.0015;
  // Fog: a desaturated sky (blue in clear weather) and a bright dark channel
  // (airlight added everywhere).
  s->fog_score = (0.125 - s->sky_saturation) / 0.04 + 0.5 * (s->dark_channel - 0.40) / 0.08;
  // Urban: the sides above the horizon are not sky (buildings), unless green
  // (trees along a rural road or a freeway).
  s->urban_score = (s->side_structure - 0.06) / 0.02 - 60 * s->side_green;

  s->night = f.light == Light::kNight;
  s->featureless = featureless;
  const vision::WeatherCall call = vision::ClassifyWeather(vision::DefaultWeatherModel(), *s, featureless);
  f.weather = call.weather;
  s->weather_novelty = call.novelty;

  if (!featureless) {
    f.road_type = s->urban_score > 0 ? RoadType::kUrban : RoadType::kHighway;
    // Visibility: the fit in fog; in clear or rainy frames the fit is the
    // lower bound of a long range the camera cannot resolve.
    switch (f.weather) {
      case Weather::kFog:
        // Without a usable ground profile, a typical fog value.
        f.visibility_m = std::round(std::clamp(haze.rows >= 6 ? vis_fit : 80.0, 10.0, 1000.0));
        break;
      case Weather::kRain:
        f.visibility_m = std::round(std::clamp(vis_fit, 150.0, 1000.0));
        break;
      case Weather::kUnknown:  // unsure: the fit, without a clear day's floor
        f.visibility_m = std::round(std::clamp(vis_fit, 10.0, 1000.0));
        break;
      default:
        f.visibility_m = std::round(std::clamp(vis_fit, 1000.0, 5000.0));
        break;
    }
    if (f.light == Light::kNight) f.visibility_m = std::min(*f.visibility_m, 100.0);
    Camera cam640 = cam;
    cam640.f_px *= static_cast<double>(g640.cols) / W;
    cam640.horizon *= static_cast<double>(g640.rows) / H;
    int blobs = 0;
    // Vehicles within what the fog lets the camera see, on the road: up to two
    // lanes aside on a highway, one downtown.
    const double max_d = std::min(150.0, 0.9 * vis_fit);
    const double max_lat = f.road_type == RoadType::kUrban ? 5.0 : 2.2 * kLaneWidthM;
    int vehicles = CountVehicles(g640, cam640, airlight, max_d, max_lat, &blobs, &s->road_luma);
    s->vehicle_blobs = blobs;
    cv::Mat bgr640;
    cv::resize(src, bgr640, g640.size(), 0, 0, cv::INTER_AREA);
    const LaneCount lc = CountLanes(g640, bgr640, cam640, haze.beta);
    s->marking_lines = lc.markings;
    f.lane_markings = lc.markings > 0;
    f.lanes = std::max(1, lc.lanes);
    f.vehicles_ahead = vehicles;
    f.traffic = vehicles <= 1   ? Traffic::kLight
                : vehicles <= 4 ? Traffic::kModerate
                                : Traffic::kHeavy;
    if (options.detect_pedestrians && f.road_type == RoadType::kUrban) {
      cv::Mat big = src;
      if (src.cols != kHogWidth) {
        cv::resize(src, big, cv::Size(kHogWidth, static_cast<int>(std::lround(kHogWidth * aspect))),
                   0, 0, src.cols > kHogWidth ? cv::INTER_AREA : cv::INTER_LINEAR);
      }
      f.pedestrians = CountPedestrians(big, s->horizon_frac);
    } else {
      f.pedestrians = 0;
    }
  }
  SceneAnalysis out;
  out.facts = f;
  out.confidence = std::round(call.confidence * 100) / 100;
  out.weather_p = call.p;
  out.unsure = call.unsure;
  out.description = Describe(f);
  s->ms = Now() - t0;
  return out;
}

// Process-wide tuning for a frame loop: one thread for OpenCV, and keep
// freed frame buffers in the heap (glibc would return them to the kernel and
// take page faults again on the next frame: a fifth of the cost).
void TuneProcess(const LocalSceneAnalyzerOptions& o) {
  if (o.single_threaded) cv::setNumThreads(1);
  if (o.keep_buffers) {
    mallopt(M_MMAP_THRESHOLD, 32 << 20);
    mallopt(M_TRIM_THRESHOLD, 128 << 20);
  }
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
