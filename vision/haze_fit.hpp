// Extinction (haze) fits along the road (private to scadas_vision).
#pragma once

#include <opencv2/core.hpp>
#include <vector>

#include "road_camera.hpp"

namespace scadas::vision {

// A line l = intercept - beta * d through (distance, log contrast) points.
struct HazeFit {
  double beta = 0;
  int rows = 0;          // rows behind the chosen fit
  double range_m = 0;    // distance range those rows cover
  double intercept = 0;  // ln(A - J) at d = 0
};

// Least squares of l = a + slope * d over the points, one pass of outlier
// rejection (markings, streaks crossing a strip). rows is 0 when fewer than
// six points (before or after the rejection) leave nothing to fit.
HazeFit FitLine(const std::vector<double>& ds, const std::vector<double>& ls);

// Koschmieder along the ground: in a strip of constant lateral position the
// minimum colour channel of row y rises towards the airlight A as the ground
// recedes, m = A - (A - J) exp(-beta d(y)); a line through ln(A - m)
// against d gives -beta. Strips follow the lanes ahead (and the ground
// beside the road); a strip stops where something stands on it (a sudden
// darkening: a vehicle's shadow or body), and the strips that see farthest
// decide. `min_rgb` is the per-pixel minimum over the colour channels,
// `airlight` on the same 0..255 scale. rows is 0 when no strip gives a fit.
HazeFit FitHaze(const cv::Mat& min_rgb, double airlight, const Camera& cam);

}  // namespace scadas::vision
