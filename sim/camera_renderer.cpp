// The front-camera renderer: albedo layers with a depth buffer, then light,
// then the wet road's mirror image, then fog per pixel depth, then rain or
// falling snow in front of everything (spray, drops on the glass, sometimes
// streaks; flakes).
#include "scadas/sim/camera_renderer.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>
#include <random>
#include <utility>
#include <vector>

#include "camera_geometry.hpp"
#include "camera_output.hpp"
#include "camera_scene.hpp"
#include "camera_weather.hpp"
#include "scadas/core/road_conditions.hpp"

namespace scadas {

namespace {

constexpr double kHorizontalFovDeg = 70;

// The renderer's private drawing steps (camera_*.hpp beside this file).
using render::AddHalos;
using render::ApplyFog;
using render::Bgr;
using render::Camera;
using render::CoverRoadWithSnow;
using render::DescribeGroundTruth;
using render::DrawBuildings;
using render::DrawMarkings;
using render::DrawRain;
using render::DrawSnowfall;
using render::DrawVehicles;
using render::EncodeJpeg;
using render::FillGround;
using render::FillPoly;
using render::kNearDrawM;
using render::kSkyDepth;
using render::Layout;
using render::MakeLayout;
using render::MirrorOnWetRoad;
using render::NightFogAirlight;
using render::Palette;
using render::Window;

}  // namespace

double DefaultFogBeta(Weather w) { return 3.912 / TypicalVisibilityM(w); }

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
  // A weather that lies white on the ground (snow): white ground, slush on
  // the road, flakes before the lens (the table's white_cover).
  const WeatherRow* weather_row = FindWeather(weather);
  const bool snow = weather_row && weather_row->white_cover;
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
  if (snow) {  // a bright, flat overcast over white ground
    if (!v.night) {
      pal.sky_top = Bgr(188, 186, 184);
      pal.sky_horizon = Bgr(212, 211, 210);
      pal.airlight = Bgr(210, 210, 212);
    }
    pal.ground = v.night ? Bgr(150, 150, 155) : Bgr(236, 237, 240);
    pal.asphalt = Bgr(78, 78, 82);  // wet, dark tracks
  }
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
  if (snow) CoverRoadWithSnow(c, l, v.lanes, img, depth);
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
  const float day_light = weather == Weather::kClear ? 1.f : wet ? 0.75f : snow ? 0.92f : 0.85f;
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
  // Lit night fog haloes the emissive light alone: keep the frame without it.
  const bool lit_fog = v.night && weather == Weather::kFog;
  const cv::Mat3f unlit = lit_fog ? img.clone() : cv::Mat3f();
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

  if (lit_fog) {
    ApplyFog(depth, beta, NightFogAirlight(rng), false, img);
    AddHalos(cv::Mat3f(cv::max(img - unlit, 0.0)), beta, img);
  } else {
    ApplyFog(depth, beta, pal.airlight, weather == Weather::kClear, img);
  }
  if (wet) DrawRain(c, v, v.night ? Bgr(70, 70, 72) : pal.airlight * 0.95f, rng, img);
  if (snow) DrawSnowfall(c, v.night, rng, img);

  auto jpeg = EncodeJpeg(img, o.jpeg_quality);
  if (!jpeg.ok()) return jpeg.status();
  RenderedFrame f;
  f.jpeg = std::move(*jpeg);
  DescribeGroundTruth(v, o, urban, weather, beta, &f);
  return f;
}

}  // namespace scadas
