#include "haze_fit.hpp"

#include <algorithm>
#include <cmath>
#include <numeric>

namespace scadas::vision {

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

}  // namespace scadas::vision
