// Road markings, buildings and vehicles of a camera frame (see
// camera_scene.hpp).
#include "camera_scene.hpp"

#include <algorithm>
#include <cmath>

namespace scadas::render {

void DrawMarkings(const Camera& c, const CameraView& v, const Layout& l, bool urban,
                  std::mt19937& rng, cv::Mat3f& img, cv::Mat1f& depth) {
  const cv::Vec3f white = Bgr(225, 225, 225), yellow = Bgr(40, 190, 230);
  const double hw = 0.075;  // half a 15 cm line
  const double period = urban ? 9 : 12, dash = 3;
  double phase = std::uniform_real_distribution<double>(0, period)(rng);
  auto dashed = [&](double lat) {
    for (double d = phase - period; d < 160; d += period) {
      FillGround(c, img, depth, d, d + dash, lat - hw, lat + hw, white);
    }
  };
  for (int i = 1; i < v.lanes; ++i) dashed(l.right_edge + i * l.lane_w);
  if (urban) {
    // Double yellow centre line, opposite lanes dashed, white edge lines.
    FillGround(c, img, depth, 1, 300, l.left_edge - 0.2 - hw, l.left_edge - 0.2 + hw, yellow);
    FillGround(c, img, depth, 1, 300, l.left_edge + 0.2 - hw, l.left_edge + 0.2 + hw, yellow);
    if (l.far_left - l.left_edge > l.lane_w * 1.5) dashed(l.left_edge + l.lane_w);
    FillGround(c, img, depth, 1, 300, l.right_edge + 0.3 - hw, l.right_edge + 0.3 + hw, white);
  } else {
    FillGround(c, img, depth, 1, 400, l.right_edge + 0.3 - hw, l.right_edge + 0.3 + hw, white);
    FillGround(c, img, depth, 1, 400, l.left_edge - hw, l.left_edge + hw, yellow);
  }
}

void DrawBuildings(const Camera& c, const Layout& l, std::mt19937& rng, cv::Mat3f& img,
                   cv::Mat1f& depth, std::vector<Window>* windows) {
  std::uniform_real_distribution<double> u(0, 1);
  struct Block {
    double d1, d2, lat, height;
    cv::Vec3f color;
  };
  std::vector<Block> blocks;
  const cv::Vec3f tones[] = {Bgr(120, 130, 150), Bgr(90, 100, 130),  Bgr(150, 150, 145),
                             Bgr(80, 90, 110),   Bgr(140, 120, 100), Bgr(110, 110, 120)};
  for (int side = 0; side < 2; ++side) {
    double lat = side == 0 ? l.right_edge - 3.5 : l.far_left + 3.5;
    double d = 2 + 10 * u(rng);
    while (d < 260) {
      double len = 15 + 30 * u(rng);
      blocks.push_back({d, d + len, lat, 8 + 32 * u(rng), tones[rng() % 6]});
      d += len + (u(rng) < 0.3 ? 12 : 1.5);  // a cross street now and then
    }
  }
  std::sort(blocks.begin(), blocks.end(),
            [](const Block& a, const Block& b) { return a.d1 > b.d1; });
  for (const Block& b : blocks) {
    const double d1 = std::max(b.d1, kNearDrawM);
    // Side wall: depth along a column x is f·|lat|/|x - cx|.
    std::vector<cv::Point2f> wall{c.Project(d1, b.lat, 0), c.Project(b.d2, b.lat, 0),
                                  c.Project(b.d2, b.lat, b.height), c.Project(d1, b.lat, b.height)};
    const double lat = b.lat;
    FillPoly(img, depth, wall, b.color, [&c, lat](int x, int) {
      double dx = std::max(0.5, std::abs(x - c.cx));
      return static_cast<float>(c.f * std::abs(lat) / dx);
    });
    // Front face, 20 m deep away from the road, at distance d1.
    double outer = b.lat + (b.lat < 0 ? -20 : 20);
    if (b.d1 > kNearDrawM) {
      std::vector<cv::Point2f> face{c.Project(d1, b.lat, 0), c.Project(d1, outer, 0),
                                    c.Project(d1, outer, b.height), c.Project(d1, b.lat, b.height)};
      float fd = static_cast<float>(d1);
      FillPoly(img, depth, face, b.color * 0.8f, [fd](int, int) { return fd; });
    }
    // Windows on the side wall: 1.5 m wide, 1.6 m tall, every 3 m and every floor.
    for (double wd = b.d1 + 1.5; wd + 1.5 < b.d2; wd += 3) {
      if (wd < 3) continue;
      for (double z = 3; z + 2 < b.height; z += 3.2) {
        windows->push_back({{c.Project(wd, b.lat, z), c.Project(wd + 1.5, b.lat, z),
                             c.Project(wd + 1.5, b.lat, z + 1.6), c.Project(wd, b.lat, z + 1.6)},
                            u(rng) < 0.35});
      }
    }
  }
}

void DrawVehicles(const Camera& c, const CameraView& v, std::mt19937& rng, cv::Mat3f& img,
                  cv::Mat1f& depth, std::vector<cv::Rect>* tail_lights) {
  const cv::Vec3f paints[] = {Bgr(40, 40, 200),   Bgr(200, 200, 200), Bgr(30, 30, 30),
                              Bgr(160, 90, 30),   Bgr(60, 140, 60),   Bgr(120, 120, 120),
                              Bgr(240, 240, 240), Bgr(20, 120, 200)};
  std::vector<const CameraVehicle*> order;
  for (const CameraVehicle& cv_ : v.vehicles) {
    if (cv_.distance_m >= 3 && cv_.distance_m <= kMaxDrawDistanceM) order.push_back(&cv_);
  }
  std::sort(order.begin(), order.end(),
            [](auto* a, auto* b) { return a->distance_m > b->distance_m; });
  for (const CameraVehicle* p : order) {
    const double d = p->distance_m;
    const double w = p->truck ? 2.5 : p->width_m, h = p->truck ? 3.6 : p->height_m;
    cv::Point2f bl = c.Project(d, p->lateral_m + w / 2, 0);
    cv::Point2f tr = c.Project(d, p->lateral_m - w / 2, h);
    const float fd = static_cast<float>(d);
    auto at = [fd](int, int) { return fd; };
    cv::Vec3f paint = p->truck ? Bgr(200, 205, 210) : paints[rng() % 8];
    const float bw = tr.x - bl.x, bh = bl.y - tr.y;
    // Shadow, body, rear window, bumper.
    FillPoly(img, depth,
             {{bl.x - bw * 0.05f, bl.y},
              {tr.x + bw * 0.05f, bl.y},
              {tr.x + bw * 0.02f, bl.y + bh * 0.06f},
              {bl.x - bw * 0.02f, bl.y + bh * 0.06f}},
             Bgr(20, 20, 20), [&depth](int x, int y) { return depth(y, x); });
    FillPoly(img, depth, {{bl.x, bl.y}, {tr.x, bl.y}, {tr.x, tr.y}, {bl.x, tr.y}}, paint, at);
    if (!p->truck) {
      FillPoly(img, depth,
               {{bl.x + bw * 0.12f, tr.y + bh * 0.08f},
                {tr.x - bw * 0.12f, tr.y + bh * 0.08f},
                {tr.x - bw * 0.08f, tr.y + bh * 0.38f},
                {bl.x + bw * 0.08f, tr.y + bh * 0.38f}},
               Bgr(45, 35, 30), at);
    }
    FillPoly(img, depth,
             {{bl.x, bl.y - bh * 0.15f}, {tr.x, bl.y - bh * 0.15f}, {tr.x, bl.y}, {bl.x, bl.y}},
             paint * 0.5f, at);
    float ly = bl.y - bh * (p->truck ? 0.2f : 0.45f);
    float lw = std::max(1.f, bw * 0.14f), lh = std::max(1.f, bh * 0.09f);
    tail_lights->push_back(
        cv::Rect(cv::Point(static_cast<int>(bl.x + bw * 0.04f), static_cast<int>(ly)),
                 cv::Size(static_cast<int>(lw), static_cast<int>(lh))));
    tail_lights->push_back(
        cv::Rect(cv::Point(static_cast<int>(tr.x - bw * 0.04f - lw), static_cast<int>(ly)),
                 cv::Size(static_cast<int>(lw), static_cast<int>(lh))));
  }
}

}  // namespace scadas::render
