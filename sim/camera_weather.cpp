// Rain, fog and snow on a camera frame (see camera_weather.hpp).
//
// Rain as it mostly shows on a camera (streaks are rare in real footage).
#include "camera_weather.hpp"

#include <algorithm>
#include <cmath>
#include <opencv2/imgproc.hpp>

namespace scadas::render {
namespace {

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
    for (int y = std::max(0, static_cast<int>(y0 - r));
         y < std::min(H, static_cast<int>(y0 + r) + 1); ++y) {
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

void ApplyFog(const cv::Mat1f& depth, double beta, const cv::Vec3f& airlight, bool clear_sky,
              cv::Mat3f& img) {
  for (int y = 0; y < img.rows; ++y) {
    cv::Vec3f* row = img.ptr<cv::Vec3f>(y);
    const float* drow = depth.ptr<float>(y);
    for (int x = 0; x < img.cols; ++x) {
      if (drow[x] >= kSkyDepth && clear_sky) continue;
      float t = static_cast<float>(std::exp(-beta * std::min<double>(drow[x], 1e4)));
      row[x] = row[x] * t + airlight * (1 - t);
    }
  }
}

cv::Vec3f NightFogAirlight(std::mt19937& rng) {
  std::uniform_real_distribution<double> u(0, 1);
  const bool sodium = u(rng) < 0.5;
  const double level = 0.4 + 0.6 * u(rng);
  return (sodium ? Bgr(40, 105, 170) : Bgr(118, 118, 124)) * static_cast<float>(level);
}

void AddHalos(const cv::Mat3f& lights, double beta, cv::Mat3f& img) {
  const double w = img.cols;
  const double thick = std::clamp(beta / 0.05, 0.2, 2.0);  // 1 at about 80 m of visibility
  cv::Mat3f near_halo, wide_glow;
  cv::GaussianBlur(lights, near_halo, cv::Size(0, 0), w / 160 * (1 + thick));
  cv::GaussianBlur(lights, wide_glow, cv::Size(0, 0), w / 30);
  img += near_halo * (0.8 * thick) + wide_glow * (0.35 * thick);
}

void DrawRain(const Camera& c, const CameraView& v, const cv::Vec3f& mist, std::mt19937& rng,
              cv::Mat3f& img) {
  DrawSpray(c, v, mist, img);
  // The wipers: just after a sweep the glass is clear (no drops, no film),
  // so neither blur nor drops alone can tell rain.
  std::uniform_real_distribution<double> u(0, 1);
  const double since_sweep = u(rng);
  if (since_sweep > 0.3) DrawWindscreenDrops(rng, img);
  std::uniform_real_distribution<double> ux(0, img.cols), uy(0, img.rows), ul(8, 24), u01(0, 1);
  const double streak_density = u01(rng) < 0.4 ? 0 : 0.3 + 0.7 * u01(rng);
  if (streak_density > 0) {
    cv::Mat3f streaks = img.clone();
    const cv::Scalar sc = v.night ? cv::Scalar(120, 120, 120) : cv::Scalar(225, 225, 225);
    const int n = static_cast<int>(streak_density * img.cols * img.rows / 600);
    for (int i = 0; i < n; ++i) {
      double x = ux(rng), y = uy(rng), len = ul(rng) * img.rows / 360.0;
      cv::line(streaks, cv::Point2d(x, y), cv::Point2d(x - len * 0.25, y + len), sc, 1,
               cv::LINE_AA);
    }
    cv::addWeighted(img, 0.7, streaks, 0.3, 0, img);
  }
  if (since_sweep > 0.5)
    cv::GaussianBlur(img, img, cv::Size(0, 0), img.cols / 400.0 * (2 * since_sweep - 0.4));
}

void CoverRoadWithSnow(const Camera& c, const Layout& l, int lanes, cv::Mat3f& img,
                       cv::Mat1f& depth) {
  // Packed snow over the lanes, the asphalt showing only in the wheel tracks.
  const cv::Vec3f slush = Bgr(212, 213, 216), track = Bgr(85, 85, 88);
  FillGround(c, img, depth, kNearDrawM, 1000, l.right_edge, l.left_edge, slush);
  for (int i = 0; i < lanes; ++i) {
    const double centre = l.right_edge + (i + 0.5) * l.lane_w;
    for (double side : {-0.8, 0.8}) {
      FillGround(c, img, depth, kNearDrawM, 1000, centre + side - 0.28, centre + side + 0.28,
                 track);
    }
  }
}

void DrawSnowfall(const Camera& c, bool night, std::mt19937& rng, cv::Mat3f& img) {
  const int W = img.cols, H = img.rows;
  std::uniform_real_distribution<double> u(0, 1);
  const double density = 0.3 + 0.7 * u(rng);  // light to heavy snowfall
  const int n = static_cast<int>(density * W * H / 260);
  cv::Mat1f alpha(H, W, 0.f);
  cv::Mat3f flakes(H, W, cv::Vec3f(0, 0, 0));
  const double px = W / 640.0;
  for (int i = 0; i < n; ++i) {
    const double x = u(rng) * W, y = u(rng) * H;
    // Near flakes (rare) are big and soft; most are small and far.
    const double near = std::pow(u(rng), 3);
    const double r = (0.7 + 3.5 * near) * px;
    float level = 240;
    if (night) {  // lit by the low beams: bright in front, dim at the sides
      const double off = std::abs(x - c.cx) / c.f;
      level = static_cast<float>(240 * (0.25 + 0.7 * std::exp(-std::pow(off / 0.6, 2))));
    }
    const float a = static_cast<float>(0.55 + 0.35 * u(rng));
    cv::circle(alpha, cv::Point2d(x, y), std::max(1, static_cast<int>(std::lround(r))),
               cv::Scalar(a), cv::FILLED, cv::LINE_AA);
    cv::circle(flakes, cv::Point2d(x, y), std::max(1, static_cast<int>(std::lround(r))),
               cv::Scalar::all(level * a), cv::FILLED, cv::LINE_AA);  // premultiplied
  }
  cv::GaussianBlur(alpha, alpha, cv::Size(0, 0), 0.7 * px);
  cv::GaussianBlur(flakes, flakes, cv::Size(0, 0), 0.7 * px);
  for (int y = 0; y < H; ++y) {
    for (int x = 0; x < W; ++x) {
      const float a = std::min(1.f, alpha(y, x));
      if (a > 0.002f) img(y, x) = img(y, x) * (1 - a) + flakes(y, x);
    }
  }
}

}  // namespace scadas::render
