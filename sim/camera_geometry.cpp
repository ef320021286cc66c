// Drawing primitives of the camera renderer (see camera_geometry.hpp).
#include "camera_geometry.hpp"

#include <algorithm>
#include <cmath>
#include <opencv2/imgproc.hpp>

namespace scadas::render {

cv::Vec3f Bgr(double b, double g, double r) {
  return {static_cast<float>(b), static_cast<float>(g), static_cast<float>(r)};
}

void FillPoly(cv::Mat3f& img, cv::Mat1f& depth, const std::vector<cv::Point2f>& ptsf,
              const cv::Vec3f& color, const std::function<float(int, int)>& depth_at) {
  std::vector<cv::Point> pts;
  pts.reserve(ptsf.size());
  for (const auto& p : ptsf) {
    pts.emplace_back(static_cast<int>(std::lround(std::clamp(p.x, -4000.f, 4000.f))),
                     static_cast<int>(std::lround(std::clamp(p.y, -4000.f, 4000.f))));
  }
  cv::Rect box = cv::boundingRect(pts) & cv::Rect(0, 0, img.cols, img.rows);
  if (box.empty()) return;
  cv::Mat1b mask(box.size(), uchar{0});
  std::vector<cv::Point> local;
  for (const auto& p : pts) local.emplace_back(p.x - box.x, p.y - box.y);
  cv::fillPoly(mask, std::vector<std::vector<cv::Point>>{local}, cv::Scalar(255), cv::LINE_AA);
  for (int y = 0; y < box.height; ++y) {
    const uchar* m = mask.ptr<uchar>(y);
    cv::Vec3f* row = img.ptr<cv::Vec3f>(y + box.y);
    float* drow = depth.ptr<float>(y + box.y);
    for (int x = 0; x < box.width; ++x) {
      if (m[x] == 0) continue;
      float a = m[x] / 255.f;
      int gx = x + box.x;
      row[gx] = row[gx] * (1 - a) + color * a;
      if (a > 0.5f) drow[gx] = depth_at(gx, y + box.y);
    }
  }
}

void FillGround(const Camera& c, cv::Mat3f& img, cv::Mat1f& depth, double d1, double d2, double l1,
                double l2, const cv::Vec3f& color) {
  d1 = std::max(d1, kNearDrawM);
  if (d2 <= d1) return;
  std::vector<cv::Point2f> q{c.Project(d1, l1, 0), c.Project(d1, l2, 0), c.Project(d2, l2, 0),
                             c.Project(d2, l1, 0)};
  FillPoly(img, depth, q, color, [&](int x, int y) { return depth(y, x); });
}

Layout MakeLayout(const CameraView& v, bool urban) {
  Layout l;
  l.lane_w = urban ? 3.2 : 3.6;
  l.right_edge = -(v.ego_lane + 0.5) * l.lane_w;
  l.left_edge = (v.lanes - v.ego_lane - 0.5) * l.lane_w;
  l.far_left = urban ? l.left_edge + std::min(v.lanes, 2) * l.lane_w : l.left_edge + 1.2;
  return l;
}

}  // namespace scadas::render
