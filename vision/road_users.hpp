// Vehicles and pedestrians ahead (private to scadas_vision).
#pragma once

#include <opencv2/core.hpp>

#include "road_camera.hpp"

namespace scadas::vision {

struct VehicleCount {
  int vehicles = 0;      // a wide blob can be two vehicles side by side
  int blobs = 0;         // dark bands accepted as vehicles
  double road_luma = 0;  // the road surface in front, / 255 (0 when the frame is too short)
};

// Vehicles: the dark band a vehicle casts on the road (its shadow, bumper
// and rear window), found against what the road itself would look like at
// that row: the near road surface J fading into the airlight A as
// A - (A - J) exp(-beta d). Candidates must be as wide as a vehicle at their
// row; a candidate right above an accepted one is the same vehicle (its
// rear window). Only within `max_distance_m` ahead and `max_lateral_m`
// aside of the camera axis.
VehicleCount CountVehicles(const cv::Mat& gray, const Camera& cam, double airlight,
                           double max_distance_m, double max_lateral_m);

// People standing on the road, with OpenCV's default HOG detector at one
// scale (about 128 px tall or more in the kHogWidth frame `bgr640`).
// Thread-safety: one detector per thread.
int CountPedestrians(const cv::Mat& bgr640, double horizon_frac);

}  // namespace scadas::vision
