// The camera renderer's drawing primitives: the pinhole camera over a flat
// road, the palette, polygons filled into the albedo image and the depth
// buffer, and where the road's edges lie.
//
// Private to scadas_sim.
#pragma once

#include <functional>
#include <opencv2/core.hpp>
#include <vector>

#include "scadas/sim/camera_renderer.hpp"

namespace scadas::render {

constexpr float kSkyDepth = 1e6f;
constexpr double kNearDrawM = 1.0;

struct Camera {
  double f, cx, hy;
  int w, h;
  // Image point of a world point `d` ahead, `lat` to the left, `z` up.
  cv::Point2f Project(double d, double lat, double z) const {
    return {static_cast<float>(cx - f * lat / d),
            static_cast<float>(hy + f * (kCameraHeightM - z) / d)};
  }
};

struct Palette {
  cv::Vec3f sky_top, sky_horizon, ground, asphalt, airlight;
};

cv::Vec3f Bgr(double b, double g, double r);

// Fills a polygon into the albedo image and, through `depth_at`, the depth
// buffer (painter's order: the caller draws far to near).
void FillPoly(cv::Mat3f& img, cv::Mat1f& depth, const std::vector<cv::Point2f>& ptsf,
              const cv::Vec3f& color, const std::function<float(int, int)>& depth_at);

// A flat quad on the road surface between distances d1 < d2 and lateral
// offsets l1..l2; depth is the ground depth already in the buffer.
void FillGround(const Camera& c, cv::Mat3f& img, cv::Mat1f& depth, double d1, double d2, double l1,
                double l2, const cv::Vec3f& color);

struct Layout {
  double lane_w;
  double right_edge;  // lateral of the right road edge (negative)
  double left_edge;   // lateral of the left edge of our direction
  double far_left;    // left edge of the whole carriageway (urban: opposite lanes)
};

Layout MakeLayout(const CameraView& v, bool urban);

}  // namespace scadas::render
