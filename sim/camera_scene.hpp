// What stands on and beside the road in a camera frame: lane markings,
// buildings with their windows, the vehicles ahead with their tail lights.
// Each draws far to near into the albedo image and the depth buffer.
//
// Private to scadas_sim.
#pragma once

#include <opencv2/core.hpp>
#include <random>
#include <vector>

#include "camera_geometry.hpp"

namespace scadas::render {

void DrawMarkings(const Camera& c, const CameraView& v, const Layout& l, bool urban,
                  std::mt19937& rng, cv::Mat3f& img, cv::Mat1f& depth);

struct Window {
  std::vector<cv::Point2f> quad;
  bool lit;
};

// Buildings along both sides: a side wall facing the street, a front face
// towards the camera, windows (lit at random at night, emissive).
void DrawBuildings(const Camera& c, const Layout& l, std::mt19937& rng, cv::Mat3f& img,
                   cv::Mat1f& depth, std::vector<Window>* windows);

void DrawVehicles(const Camera& c, const CameraView& v, std::mt19937& rng, cv::Mat3f& img,
                  cv::Mat1f& depth, std::vector<cv::Rect>* tail_lights);

}  // namespace scadas::render
