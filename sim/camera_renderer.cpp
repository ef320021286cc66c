// The front-camera renderer: albedo layers with a depth buffer, then light,
// then the wet road's mirror image, then fog per pixel depth, then rain in
// front of everything (spray, drops on the glass, sometimes streaks).
#include "scadas/sim/camera_renderer.hpp"

#include <algorithm>
#include <cmath>
#include <functional>
#include <limits>
#include <numbers>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <random>

namespace scadas {

namespace {

constexpr float kSkyDepth = 1e6f;
constexpr double kNearDrawM = 1.0;
constexpr double kHorizontalFovDeg = 70;
constexpr double kTruthRangeM = 150;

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

cv::Vec3f Bgr(double b, double g, double r) {
  return {static_cast<float>(b), static_cast<float>(g), static_cast<float>(r)};
}

// Fills a polygon into the albedo image and, through `depth_at`, the depth
// buffer (painter's order: the caller draws far to near).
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

// A flat quad on the road surface between distances d1 < d2 and lateral
// offsets l1..l2; depth is the ground depth already in the buffer.
void FillGround(const Camera& c, cv::Mat3f& img, cv::Mat1f& depth, double d1, double d2, double l1,
                double l2, const cv::Vec3f& color) {
  d1 = std::max(d1, kNearDrawM);
  if (d2 <= d1) return;
  std::vector<cv::Point2f> q{c.Project(d1, l1, 0), c.Project(d1, l2, 0), c.Project(d2, l2, 0),
                             c.Project(d2, l1, 0)};
  FillPoly(img, depth, q, color, [&](int x, int y) { return depth(y, x); });
}

struct Layout {
  double lane_w;
  double right_edge;  // lateral of the right road edge (negative)
  double left_edge;   // lateral of the left edge of our direction
  double far_left;    // left edge of the whole carriageway (urban: opposite lanes)
};

Layout MakeLayout(const CameraView& v, bool urban) {
  Layout l;
  l.lane_w = urban ? 3.2 : 3.6;
  l.right_edge = -(v.ego_lane + 0.5) * l.lane_w;
  l.left_edge = (v.lanes - v.ego_lane - 0.5) * l.lane_w;
  l.far_left = urban ? l.left_edge + std::min(v.lanes, 2) * l.lane_w : l.left_edge + 1.2;
  return l;
}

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

struct Window {
  std::vector<cv::Point2f> quad;
  bool lit;
};

// Buildings along both sides: a side wall facing the street, a front face
// towards the camera, windows (lit at random at night, emissive).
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

struct TailLight {
  cv::Rect r;
};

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

Traffic TrafficFromCount(int n) {
  if (n <= 1) return Traffic::kLight;
  if (n <= 4) return Traffic::kModerate;
  return Traffic::kHeavy;
}

// Rain as it mostly shows on a camera (streaks are rare in real footage).
//
// Wet road: the water film mirrors what stands on the road about its contact
// row (the sky about the horizon, a vehicle about its bottom edge), strongest
// at grazing angles near the horizon (Fresnel), smeared along the columns by
// the film's ripples.
void MirrorOnWetRoad(const Camera& c, const Layout& l, cv::Mat3f& img, const cv::Mat1f& depth) {
  const int H = img.rows, W = img.cols;
  cv::Mat3f mirrored = img.clone();
  cv::Mat1f reflectivity(H, W, 0.f);
  const int top = static_cast<int>(std::ceil(c.hy)) + 1;
  for (int x = 0; x < W; ++x) {
    int contact = static_cast<int>(std::floor(c.hy));
    for (int y = top; y < H; ++y) {
      const float d = depth(y, x);
      const double dg = c.f * kCameraHeightM / (y - c.hy);
      if (std::abs(d - dg) > 0.03 * dg + 0.05) {  // a vehicle or a wall, not the road
        contact = y;
        continue;
      }
      const double lat = (c.cx - x) * dg / c.f;
      const int src = 2 * contact - y;
      if (lat < l.right_edge || lat > l.far_left || src < 0) continue;
      mirrored(y, x) = img(src, x);
      reflectivity(y, x) = static_cast<float>(0.12 + 0.5 * std::exp(-(y - c.hy) / (0.1 * H)));
    }
  }
  cv::blur(mirrored, mirrored, cv::Size(1, std::max(3, H / 60)));
  for (int y = top; y < H; ++y) {
    for (int x = 0; x < W; ++x) {
      const float r = reflectivity(y, x);
      if (r > 0) img(y, x) = img(y, x) * (1 - r) + mirrored(y, x) * r;
    }
  }
}

// Spray thrown up behind the vehicles ahead: a bright mist around their
// wheels, thicker for near and fast ones.
void DrawSpray(const Camera& c, const CameraView& v, const cv::Vec3f& mist, cv::Mat3f& img) {
  cv::Mat1f alpha(img.rows, img.cols, 0.f);
  for (const CameraVehicle& p : v.vehicles) {
    if (p.distance_m < 3 || p.distance_m > 90) continue;
    const double w = p.truck ? 2.5 : p.width_m;
    cv::Point2f bl = c.Project(p.distance_m, p.lateral_m + w / 2, 0);
    cv::Point2f tr = c.Project(p.distance_m, p.lateral_m - w / 2, 1.0);
    const float a = static_cast<float>(0.55 * (1 - p.distance_m / 90));
    cv::ellipse(alpha,
                cv::RotatedRect(cv::Point2f((bl.x + tr.x) / 2, bl.y - (bl.y - tr.y) * 0.3f),
                                cv::Size2f(std::abs(tr.x - bl.x) * 1.3f, (bl.y - tr.y) * 1.2f), 0),
                cv::Scalar(a), cv::FILLED);
  }
  if (cv::countNonZero(alpha) == 0) return;
  cv::GaussianBlur(alpha, alpha, cv::Size(0, 0), img.cols / 60.0);
  for (int y = 0; y < img.rows; ++y) {
    for (int x = 0; x < img.cols; ++x) {
      const float a = alpha(y, x);
      if (a > 0.002f) img(y, x) = img(y, x) * (1 - a) + mist * a;
    }
  }
}

// Drops on the windscreen: out of focus, each a small lens that shows the
// blurred scene around it upside down, with a darker rim.
void DrawWindscreenDrops(std::mt19937& rng, cv::Mat3f& img) {
  const int W = img.cols, H = img.rows;
  cv::Mat3f blurred;
  cv::GaussianBlur(img, blurred, cv::Size(0, 0), W / 120.0);
  std::uniform_real_distribution<double> ux(0, W), uy(0, H), ur(3, 13);
  const int n = 12 + static_cast<int>(rng() % 40);
  for (int i = 0; i < n; ++i) {
    const double x0 = ux(rng), y0 = uy(rng), r = ur(rng) * W / 640.0;
    for (int y = std::max(0, static_cast<int>(y0 - r)); y < std::min(H, static_cast<int>(y0 + r) + 1);
         ++y) {
      for (int x = std::max(0, static_cast<int>(x0 - r));
           x < std::min(W, static_cast<int>(x0 + r) + 1); ++x) {
        const double dx = x - x0, dy = y - y0, q = std::sqrt(dx * dx + dy * dy) / r;
        if (q > 1) continue;
        const int sx = std::clamp(static_cast<int>(x0 - 2.5 * dx), 0, W - 1);
        const int sy = std::clamp(static_cast<int>(y0 - 2.5 * dy), 0, H - 1);
        const float rim = q > 0.75 ? 0.75f : 1.05f;
        const float a = static_cast<float>(q > 0.9 ? 0.5 : 0.85);
        img(y, x) = img(y, x) * (1 - a) + blurred(sy, sx) * (rim * a);
      }
    }
  }
}

}  // namespace

double DefaultFogBeta(Weather w) {
  switch (w) {
    case Weather::kFog:
      return 3.912 / 60;
    case Weather::kRain:
      return 3.912 / 300;
    default:
      return 3.912 / 1000;
  }
}

double VisibilityFromBeta(double beta) { return 3.912 / beta; }

double FocalPx(int width) {
  return width / (2 * std::tan(kHorizontalFovDeg / 2 * std::numbers::pi / 180));
}

double HorizonRow(int height) { return 0.42 * height; }

Result<RenderedFrame> RenderCameraFrame(const CameraView& v, const RenderOptions& o) {
  if (v.lanes < 1 || v.lanes > 8) return Status::InvalidArgument("lanes must be 1..8");
  if (v.ego_lane < 0 || v.ego_lane >= v.lanes) {
    return Status::InvalidArgument("ego lane must be 0..lanes-1");
  }
  if (o.width < 64 || o.height < 36 || o.width > 4096 || o.height > 4096) {
    return Status::InvalidArgument("image size must be 64x36..4096x4096");
  }
  if (o.jpeg_quality < 1 || o.jpeg_quality > 100) {
    return Status::InvalidArgument("jpeg quality must be 1..100");
  }
  const bool urban = v.road_type != RoadType::kHighway;
  const Weather weather = v.weather == Weather::kUnknown ? Weather::kClear : v.weather;
  const double beta = v.fog_beta > 0 ? v.fog_beta : DefaultFogBeta(weather);
  const bool wet = weather == Weather::kRain;
  std::mt19937 rng(v.seed);

  Camera c{FocalPx(o.width), o.width / 2.0, HorizonRow(o.height), o.width, o.height};
  cv::Mat3f img(o.height, o.width);
  cv::Mat1f depth(o.height, o.width, kSkyDepth);

  Palette pal;
  if (v.night) {
    pal = {Bgr(25, 12, 5), Bgr(55, 35, 25), Bgr(40, 45, 40), Bgr(70, 70, 72), Bgr(38, 36, 34)};
  } else if (weather == Weather::kClear) {
    pal = {Bgr(215, 160, 90), Bgr(245, 225, 200), Bgr(60, 125, 70), Bgr(95, 95, 98),
           Bgr(235, 225, 215)};
  } else {
    pal = {Bgr(150, 145, 140), Bgr(195, 192, 190), Bgr(55, 105, 60), Bgr(90, 90, 92),
           Bgr(200, 200, 200)};
  }
  if (urban) pal.ground = v.night ? Bgr(60, 60, 60) : Bgr(150, 150, 152);
  if (wet && !v.night) {  // heavier overcast than fog
    pal.sky_top = Bgr(125, 120, 118);
    pal.sky_horizon = Bgr(170, 168, 166);
    pal.airlight = Bgr(168, 168, 170);
  }
  if (wet) {
    pal.asphalt *= 0.6f;  // a wet road is darker
    pal.ground *= 0.8f;
  }

  // Sky gradient above the horizon; ground everywhere below with its depth.
  for (int y = 0; y < o.height; ++y) {
    cv::Vec3f* row = img.ptr<cv::Vec3f>(y);
    float* drow = depth.ptr<float>(y);
    if (y <= c.hy) {
      float a = static_cast<float>(y / c.hy);
      cv::Vec3f col = pal.sky_top * (1 - a) + pal.sky_horizon * a;
      for (int x = 0; x < o.width; ++x) row[x] = col;
    } else {
      float d = static_cast<float>(c.f * kCameraHeightM / (y - c.hy));
      for (int x = 0; x < o.width; ++x) {
        row[x] = pal.ground;
        drow[x] = d;
      }
    }
  }
  Layout l = MakeLayout(v, urban);
  FillGround(c, img, depth, kNearDrawM, 1000, l.right_edge, l.far_left, pal.asphalt);
  if (urban) {  // curbs
    FillGround(c, img, depth, kNearDrawM, 1000, l.right_edge - 0.25, l.right_edge,
               Bgr(190, 190, 190));
    FillGround(c, img, depth, kNearDrawM, 1000, l.far_left, l.far_left + 0.25, Bgr(190, 190, 190));
  } else {  // a concrete barrier left of the shoulder
    std::vector<cv::Point2f> barrier{
        c.Project(kNearDrawM, l.far_left, 0), c.Project(1000, l.far_left, 0),
        c.Project(1000, l.far_left, 0.8), c.Project(kNearDrawM, l.far_left, 0.8)};
    const double lat = l.far_left;
    FillPoly(img, depth, barrier, Bgr(165, 168, 170), [&c, lat](int x, int) {
      return static_cast<float>(c.f * lat / std::max(0.5, c.cx - x));
    });
  }
  DrawMarkings(c, v, l, urban, rng, img, depth);
  std::vector<Window> windows;
  if (v.buildings) DrawBuildings(c, l, rng, img, depth, &windows);
  for (const Window& w : windows) {
    if (!v.night || !w.lit) {
      FillPoly(img, depth, w.quad, Bgr(90, 70, 55), [&depth](int x, int y) { return depth(y, x); });
    }
  }
  std::vector<cv::Rect> tails;
  DrawVehicles(c, v, rng, img, depth, &tails);

  // Light: day ambient (overcast in rain/fog), or night ambient plus the
  // ego's low beams, which fall off with distance and off-axis.
  const float day_light = weather == Weather::kClear ? 1.f : wet ? 0.75f : 0.85f;
  for (int y = 0; y < o.height; ++y) {
    cv::Vec3f* row = img.ptr<cv::Vec3f>(y);
    const float* drow = depth.ptr<float>(y);
    for (int x = 0; x < o.width; ++x) {
      if (drow[x] >= kSkyDepth) continue;
      float light = day_light;
      if (v.night) {
        double off = std::abs(x - c.cx) / c.f;  // tan of the off-axis angle
        double beam = std::exp(-std::pow(drow[x] / 55.0, 2)) * std::exp(-std::pow(off / 0.5, 2));
        light = static_cast<float>(0.22 + 1.1 * beam);
      }
      row[x] *= light;
    }
  }
  // Emissive: lit windows and tail lights (brake-light red, brighter at night).
  for (const Window& w : windows) {
    if (v.night && w.lit) {
      FillPoly(img, depth, w.quad, Bgr(90, 200, 250),
               [&depth](int x, int y) { return depth(y, x); });
    }
  }
  for (const cv::Rect& r : tails) {
    cv::rectangle(img, r, v.night ? cv::Scalar(60, 60, 255) : cv::Scalar(30, 30, 190), cv::FILLED);
  }
  if (wet) MirrorOnWetRoad(c, l, img, depth);

  // Fog: I = J·t + A·(1 - t), t = exp(-β·d). The sky is the airlight in fog
  // and rain (overcast); in clear weather it keeps its gradient.
  for (int y = 0; y < o.height; ++y) {
    cv::Vec3f* row = img.ptr<cv::Vec3f>(y);
    const float* drow = depth.ptr<float>(y);
    for (int x = 0; x < o.width; ++x) {
      if (drow[x] >= kSkyDepth && weather == Weather::kClear) continue;
      float t = static_cast<float>(std::exp(-beta * std::min<double>(drow[x], 1e4)));
      row[x] = row[x] * t + pal.airlight * (1 - t);
    }
  }

  // Rain: spray, drops on the glass and a water film (blur) always; streaks
  // only in some frames (in a heavy downpour, or lit by the sun or headlights).
  if (wet) {
    DrawSpray(c, v, v.night ? Bgr(70, 70, 72) : pal.airlight * 0.95f, img);
    DrawWindscreenDrops(rng, img);
    std::uniform_real_distribution<double> ux(0, o.width), uy(0, o.height), ul(8, 24), u01(0, 1);
    const double streak_density = u01(rng) < 0.4 ? 0 : 0.3 + 0.7 * u01(rng);
    if (streak_density > 0) {
      cv::Mat3f streaks = img.clone();
      const cv::Scalar sc = v.night ? cv::Scalar(120, 120, 120) : cv::Scalar(225, 225, 225);
      const int n = static_cast<int>(streak_density * o.width * o.height / 600);
      for (int i = 0; i < n; ++i) {
        double x = ux(rng), y = uy(rng), len = ul(rng) * o.height / 360.0;
        cv::line(streaks, cv::Point2d(x, y), cv::Point2d(x - len * 0.25, y + len), sc, 1,
                 cv::LINE_AA);
      }
      cv::addWeighted(img, 0.7, streaks, 0.3, 0, img);
    }
    cv::GaussianBlur(img, img, cv::Size(0, 0), o.width / 400.0);
  }

  cv::Mat out;
  img.convertTo(out, CV_8UC3);
  std::vector<uchar> buf;
  if (!cv::imencode(".jpg", out, buf, {cv::IMWRITE_JPEG_QUALITY, o.jpeg_quality})) {
    return Status::Internal("JPEG encoding failed");
  }

  RenderedFrame f;
  f.jpeg.assign(buf.begin(), buf.end());
  f.fog_beta = beta;
  const double visibility = VisibilityFromBeta(beta);
  int seen = 0;
  nlohmann::json vehicles = nlohmann::json::array();
  for (const CameraVehicle& cv_ : v.vehicles) {
    bool drawn = cv_.distance_m >= 3 && cv_.distance_m <= kMaxDrawDistanceM;
    bool visible = drawn && cv_.distance_m <= std::min(kTruthRangeM, visibility);
    if (visible) ++seen;
    vehicles.push_back({{"distance_m", cv_.distance_m},
                        {"lateral_m", cv_.lateral_m},
                        {"truck", cv_.truck},
                        {"drawn", drawn},
                        {"visible", visible}});
  }
  f.facts.road_type = urban ? RoadType::kUrban : RoadType::kHighway;
  f.facts.weather = weather;
  f.facts.visibility_m = std::round(visibility * 10) / 10;
  f.facts.light = v.night ? Light::kNight : Light::kDay;
  f.facts.traffic = TrafficFromCount(seen);
  f.facts.lanes = v.lanes;
  f.facts.lane_markings = true;
  f.facts.vehicles_ahead = seen;
  f.truth = {{"facts", f.facts},         {"fog_beta", beta},     {"visibility_m", visibility},
             {"night", v.night},         {"lanes", v.lanes},     {"ego_lane", v.ego_lane},
             {"buildings", v.buildings}, {"vehicles", vehicles}, {"seed", v.seed},
             {"width", o.width},         {"height", o.height}};
  return f;
}

}  // namespace scadas

namespace scadas {

Result<SyntheticFrame> SyntheticScenarioFrame(const std::string& scenario, Weather weather,
                                              bool night, int index) {
  if (index < 0) return Status::InvalidArgument("frame index must be >= 0");
  const bool highway = scenario == "highway";
  if (!highway && scenario != "downtown") {
    return Status::InvalidArgument("unknown scenario '" + scenario +
                                   "' (expected highway or downtown)");
  }
  constexpr int kFramesPerLap = 24;
  const int place = index % kFramesPerLap;
  // Traffic and weather vary with the visit, places with the position on the lap.
  std::mt19937 rng(static_cast<std::uint32_t>(index * 7919 + (highway ? 1 : 2)));
  std::uniform_real_distribution<double> u(0, 1);
  SyntheticFrame f;
  CameraView& v = f.view;
  Telemetry& t = f.ego;
  v.seed = static_cast<std::uint32_t>(index + 1);
  if (highway) {
    static const char* kEdges[] = {"hw_south", "hw_east", "hw_north", "hw_west"};
    t.edge = kEdges[place / 6];
    t.pos_m = (place % 6) * 100.0 + 50;
    t.road_type = RoadType::kHighway;
    t.speed_limit_mph = 65;
    v.road_type = RoadType::kHighway;
    v.lanes = 3;
  } else {
    static const char* kEdges[] = {"main_st_w",  "main_st_e",  "first_ave",
                                   "south_st_e", "south_st_w", "west_ave"};
    t.edge = kEdges[place / 4];
    t.pos_m = (place % 4) * 45.0 + 20;
    t.road_type = RoadType::kUrban;
    t.speed_limit_mph = t.edge.rfind("main_st", 0) == 0 ? 35 : 25;
    v.road_type = RoadType::kUrban;
    v.lanes = t.edge.rfind("main_st", 0) == 0 ? 2 : 1;
    v.buildings = true;
  }
  v.ego_lane = static_cast<int>(rng() % static_cast<unsigned>(v.lanes));
  t.lane = v.ego_lane;
  const int n = static_cast<int>(rng() % 8);  // 0..7 vehicles ahead
  for (int i = 0; i < n; ++i) {
    CameraVehicle c;
    c.distance_m = 8 + 140 * u(rng);
    int lane = static_cast<int>(rng() % static_cast<unsigned>(v.lanes));
    c.lateral_m = (lane - v.ego_lane) * (highway ? 3.6 : 3.2) + (u(rng) - 0.5) * 0.6;
    c.truck = highway && lane == 0 && u(rng) < 0.4;
    v.vehicles.push_back(c);
  }
  Weather w = weather;
  bool dark = night;
  double vis = 0;
  if (w == Weather::kUnknown) {
    static const Weather kCycle[] = {Weather::kClear, Weather::kRain, Weather::kFog,
                                     Weather::kClear};
    w = kCycle[index % 4];
    dark = dark || index % 4 == 3;
  }
  if (w == Weather::kFog) vis = 40 + 110 * u(rng);
  v.weather = w;
  v.night = dark;
  v.fog_beta = vis > 0 ? 3.912 / vis : DefaultFogBeta(w);
  const double limit = *t.speed_limit_mph;
  t.speed_mph = std::round(limit * (w == Weather::kClear ? 0.95 : 0.7));
  t.set_speed_mph = t.speed_mph;
  t.time_s = index * 2.0;
  return f;
}

}  // namespace scadas
