// Lane markings: the lines that give the horizon, and the markings across
// the road that give the lane count (private to scadas_vision).
#pragma once

#include <opencv2/core.hpp>
#include <optional>

#include "road_camera.hpp"

namespace scadas::vision {

struct LaneResult {
  int marking_lines = 0;
  std::optional<double> vanishing_row;  // where the best left and right lines meet
};

// Lane markings: bright, thin, slanted lines below the horizon (Hough on a
// contrast-stretched gray frame); their vanishing point gives the horizon.
LaneResult FindLaneMarkings(const cv::Mat& gray, double horizon_guess);

// Lane markings across the road: bright narrow peaks on rows 6..30 m ahead,
// placed in metres from the camera axis; a marking is a lateral position
// seen on several rows. Lanes are the marking-to-marking gaps of lane width
// in the chain around the ego (a double line counts once). `beta` (the haze
// fit's) lowers the yellow threshold with distance.
struct LaneCount {
  int markings = 0;
  int lanes = 0;  // 0 when no marking is found
};

LaneCount CountLanes(const cv::Mat& gray, const cv::Mat& bgr, const Camera& cam, double beta);

}  // namespace scadas::vision
