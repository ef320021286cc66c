// Everything runs on a kWorkWidth (320 px) wide copy of the frame except the
// slanted-rain streaks, the vehicles, the lane count and the HOG people
// detector, which need the kHogWidth (640 px) one.
#include "frame_signals.hpp"

#include <algorithm>
#include <cmath>
#include <opencv2/imgproc.hpp>
#include <vector>

#include "haze_fit.hpp"
#include "image_decode.hpp"
#include "image_stats.hpp"
#include "lane_markings.hpp"
#include "road_camera.hpp"
#include "road_users.hpp"
#include "scene_classification.hpp"

namespace scadas::vision {
namespace {

constexpr double kLaneWidthM = 3.5;

// The frame at kWorkWidth and the images the measurements share.
struct WorkFrame {
  cv::Mat bgr, gray, hsv;              // bgr and hsv colour-balanced
  cv::Mat raw_hsv;                     // hsv as the camera saw it
  cv::Mat min_rgb;                     // per-pixel minimum over the colour channels
  cv::Mat agx, agy;                    // |Sobel x|, |Sobel y|, 16 bit
  cv::Mat mag;                         // (|gx| + |gy|) / 4, 8 bit
  double luma_mean = 0, luma_std = 0;  // 0..255
  double airlight = 0;                 // 0..255
};

// Grey-world white balance with bounded gains: each channel scaled so the
// three means agree (a strong tint is mostly undone, a blue sky over a grey
// road stays blue, and a near-black frame is not amplified into noise).
void BalanceColour(cv::Mat* bgr) {
  const cv::Scalar m = cv::mean(*bgr);
  const double grey = (m[0] + m[1] + m[2]) / 3;
  if (grey < 4) return;
  cv::Scalar gain;
  for (int c = 0; c < 3; ++c) gain[c] = std::clamp(grey / std::max(m[c], 1.0), 0.5, 2.5);
  cv::multiply(*bgr, gain, *bgr);
}

// Global photometry: brightness, contrast, colour, the dark channel, edges.
WorkFrame MeasurePhotometry(const cv::Mat& src, int H, SceneSignals* s) {
  const int W = kWorkWidth;
  WorkFrame w;
  cv::resize(src, w.bgr, cv::Size(W, H), 0, 0, src.cols > W ? cv::INTER_AREA : cv::INTER_LINEAR);
  cv::cvtColor(w.bgr, w.gray, cv::COLOR_BGR2GRAY);
  // Blue sky and vegetation are read on the colours as they came (the
  // balance can tint a grey veil blue).
  cv::cvtColor(w.bgr, w.raw_hsv, cv::COLOR_BGR2HSV);
  // The colour cues (saturation, the dark channel, the airlight) assume a
  // grey haze; sodium street light or dusk tints fog orange. Balancing the
  // channels first makes fog read as fog whatever its colour.
  BalanceColour(&w.bgr);
  cv::cvtColor(w.bgr, w.hsv, cv::COLOR_BGR2HSV);
  cv::Scalar mean, stddev;
  cv::meanStdDev(w.gray, mean, stddev);
  w.luma_mean = mean[0];
  w.luma_std = stddev[0];
  s->mean_luma = mean[0];
  s->contrast = stddev[0] / 255;
  s->saturation = cv::mean(w.hsv)[1] / 255;
  // The top of the frame: night sky and unlit facades stay dark even when
  // lit windows and headlights brighten the rest.
  s->top_luma = Percentile8(w.gray.rowRange(0, std::max(1, H * 15 / 100)), 0.5);

  // Dark channel (He et al.): per-pixel minimum over colour, then over a patch.
  std::vector<cv::Mat> ch;
  cv::split(w.bgr, ch);
  w.min_rgb = cv::min(cv::min(ch[0], ch[1]), ch[2]);
  cv::Mat dark;
  cv::erode(w.min_rgb, dark, cv::getStructuringElement(cv::MORPH_RECT, cv::Size(7, 7)));
  s->dark_channel = cv::mean(dark)[0] / 255;
  w.airlight = std::max(1, Percentile8(dark, 0.995));
  s->airlight = w.airlight / 255;

  cv::Mat gx, gy;
  cv::Sobel(w.gray, gx, CV_16S, 1, 0, 3);
  cv::Sobel(w.gray, gy, CV_16S, 0, 1, 3);
  w.agx = cv::abs(gx);
  w.agy = cv::abs(gy);
  cv::Mat mag16 = w.agx + w.agy;
  mag16.convertTo(w.mag, CV_8U, 0.25);  // 0..255
  s->edge_density = cv::countNonZero(w.mag > 20) / static_cast<double>(W * H);
  s->featureless = stddev[0] < 2.0 || (stddev[0] < 6 && s->edge_density < 0.0005);
  return w;
}

// Snow lying on the ground: the nearest ground (the bottom quarter of the
// frame, a few metres from a dash camera) is nearly as bright as the
// brightest of the frame (whatever the exposure), not dark, and has no colour (snow's albedo
// is about 0.85, asphalt's 0.1, concrete's 0.35). Fog veils it less than
// anything farther, and grass has colour. Sun-lit concrete and a wet road's
// glare pass too, so it is evidence against snow where it is missing
// (HoldToWhiteCover), not a feature of the model.
void MeasureWhiteGround(const WorkFrame& w, SceneSignals* s) {
  const int H = w.gray.rows;
  const cv::Mat near_gray = w.gray.rowRange(H * 3 / 4, H);
  cv::Mat near_sat;
  cv::extractChannel(w.raw_hsv.rowRange(H * 3 / 4, H), near_sat, 1);
  const double bright = std::max(100.0, 0.85 * Percentile8(w.gray, 0.97));
  const cv::Mat white = (near_gray >= bright) & (near_sat < 40);
  s->white_ground = cv::countNonZero(white) / static_cast<double>(near_gray.total());
}

// Upper region (above the horizon row yh): sky, buildings, rain against the sky.
void MeasureAboveHorizon(const WorkFrame& w, int yh, SceneSignals* s) {
  const int W = w.gray.cols;
  cv::Mat up_gx = w.agx.rowRange(0, yh), up_gy = w.agy.rowRange(0, yh);
  cv::Mat up_mag = w.mag.rowRange(0, yh), up_gray = w.gray.rowRange(0, yh);
  // Contrast-relative threshold so fog does not hide buildings entirely.
  double thr = std::max(6.0, 2.0 * cv::mean(up_mag)[0]);
  cv::Mat vert = (up_gx > 2 * up_gy) & (up_mag > thr);
  double area = static_cast<double>(up_mag.total());
  s->vertical_structure = cv::countNonZero(vert) / area;
  cv::Mat smooth_bright = (up_mag < 4) & (up_gray > w.luma_mean);
  s->sky_frac = cv::countNonZero(smooth_bright) / area;

  // Rain streaks: thin (< 5 px wide) bright features at least 7 px tall.
  cv::Mat opened, tophat, streaks;
  cv::morphologyEx(up_gray, opened, cv::MORPH_OPEN,
                   cv::getStructuringElement(cv::MORPH_RECT, cv::Size(5, 1)));
  cv::subtract(up_gray, opened, tophat);
  cv::threshold(tophat, streaks, 10, 255, cv::THRESH_BINARY);
  cv::morphologyEx(streaks, streaks, cv::MORPH_OPEN,
                   cv::getStructuringElement(cv::MORPH_RECT, cv::Size(1, 7)));
  s->rain_streaks = cv::countNonZero(streaks) / area;

  // Sides above the horizon against the sky in the middle of the same row:
  // buildings stand out there even in fog (they are near at the edges).
  const int side = W / 4, c0 = 2 * W / 5, c1 = 3 * W / 5;
  double acc = 0;
  int cnt = 0;
  std::vector<uchar> mid;
  for (int y = 0; y < static_cast<int>(0.9 * yh); ++y) {
    const uchar* p = w.gray.ptr<uchar>(y);
    mid.assign(p + c0, p + c1);
    std::nth_element(mid.begin(), mid.begin() + mid.size() / 2, mid.end());
    const int ref = mid[mid.size() / 2];
    for (int x = 0; x < side; ++x) {
      acc += std::abs(p[x] - ref) + std::abs(p[W - 1 - x] - ref);
      cnt += 2;
    }
  }
  s->side_structure = cnt > 0 ? acc / cnt / 255 : 0;
  s->sky_saturation = cv::mean(w.hsv.rowRange(0, yh))[1] / 255;
  // Blue sky: the clearest sign of clear weather by day (fog and overcast
  // leave the sky grey or the haze's colour).
  cv::Mat blue;
  cv::inRange(w.raw_hsv.rowRange(0, yh), cv::Scalar(95, 40, 120), cv::Scalar(130, 255, 255), blue);
  s->blue_sky = cv::countNonZero(blue) / area;
  // Vegetation beside the road (trees, hedges) is structure too, but rural.
  // Only the side regions count (the same ones as the structure cue).
  cv::Mat green;
  cv::inRange(w.raw_hsv.rowRange(0, yh), cv::Scalar(30, 35, 25), cv::Scalar(90, 255, 255), green);
  const int band = W / 4;
  const double side_px = 2.0 * band * yh;
  s->side_green =
      (cv::countNonZero(green.colRange(0, band)) + cv::countNonZero(green.colRange(W - band, W))) /
      side_px;
}

// Rain without streaks. A wet road mirrors what stands on it, so its band
// below the horizon carries vertical runs (|gx| dominates) and looks like the
// band above flipped; the sky's reflection makes it glare. Water on the
// glass blurs (little fine detail for the contrast) and overcast flattens
// the sky.
void MeasureWetRoad(const WorkFrame& w, int yh, SceneSignals* s) {
  const int W = w.gray.cols, H = w.gray.rows;
  const cv::Mat& gray = w.gray;
  const int band = std::max(4, static_cast<int>(0.18 * H));
  const int c0 = W / 4, c1 = 3 * W / 4;
  const int below0 = std::min(H - 1, yh + 2), below1 = std::min(H, below0 + band);
  const int above1 = std::max(1, yh - 1), above0 = std::max(0, above1 - (below1 - below0));
  const int rows = std::min(below1 - below0, above1 - above0);
  if (rows >= 3) {
    cv::Mat road_gx = w.agx(cv::Range(below0, below0 + rows), cv::Range(c0, c1));
    cv::Mat road_gy = w.agy(cv::Range(below0, below0 + rows), cv::Range(c0, c1));
    const double sx = cv::sum(road_gx)[0], sy = cv::sum(road_gy)[0];
    s->road_vertical = sx + sy > 0 ? sx / (sx + sy) : 0.5;
    cv::Mat below, above, flipped;
    gray(cv::Range(below0, below0 + rows), cv::Range(c0, c1)).convertTo(below, CV_32F);
    gray(cv::Range(above1 - rows, above1), cv::Range(c0, c1)).convertTo(above, CV_32F);
    cv::flip(above, flipped, 0);
    cv::Scalar mb, sb, ma, sa;
    cv::meanStdDev(below, mb, sb);
    cv::meanStdDev(flipped, ma, sa);
    if (sb[0] > 1 && sa[0] > 1) {
      s->mirror_corr = cv::mean((below - mb[0]).mul(flipped - ma[0]))[0] / (sb[0] * sa[0]);
    }
    const double sky_ref = Percentile8(gray.rowRange(0, std::max(1, yh / 2)), 0.5);
    cv::Mat road = gray(cv::Range(below0, below0 + rows), cv::Range(c0, c1));
    s->road_glare = cv::countNonZero(road > 0.8 * sky_ref) / static_cast<double>(road.total());
  }
  cv::Mat lap;
  cv::Laplacian(gray, lap, CV_16S, 1);
  s->fine_detail = cv::mean(cv::abs(lap))[0] / (w.luma_std + 1);
  cv::Scalar um, us;
  cv::meanStdDev(gray.rowRange(0, yh), um, us);
  s->sky_luma_std = us[0] / 255;
}

// Halos: fog scatters each light forward, so the ring just around the
// brightest pixels (lamps, lit windows, tail lights, a sky) stays nearly as
// bright as they are; in clear air the ring drops to the background.
void MeasureHalos(const WorkFrame& w, SceneSignals* s) {
  const int bright_level = std::max(150, Percentile8(w.gray, 0.995));
  cv::Mat bright = w.gray >= bright_level;
  if (cv::countNonZero(bright) < 4) return;
  auto grow = [&bright](int r) {
    cv::Mat out;
    cv::dilate(bright, out,
               cv::getStructuringElement(cv::MORPH_ELLIPSE, cv::Size(2 * r + 1, 2 * r + 1)));
    return out;
  };
  const cv::Mat ring = grow(5) & ~grow(1);
  if (cv::countNonZero(ring) == 0) return;
  const double background = Percentile8(w.gray, 0.5);
  const double core = cv::mean(w.gray, bright)[0], around = cv::mean(w.gray, ring)[0];
  if (core - background < 8) return;
  s->light_halo = std::clamp((around - background) / (core - background), -1.0, 1.0);
}

// Contrast into the distance: rain and fog add the same scattered light to
// everything far away, so the band just around the horizon loses its
// contrast ((p90 - p10) / (p90 + p10)); in clear air distant hills, trees and
// skyline stand out against the sky.
void MeasureFarContrast(const WorkFrame& w, int yh, SceneSignals* s) {
  const int H = w.gray.rows;
  const int b0 = std::max(0, yh - H / 10), b1 = std::min(H, yh + H / 20);
  if (b1 - b0 < 2) return;
  const cv::Mat band = w.gray.rowRange(b0, b1);
  const double lo = Percentile8(band, 0.1), hi = Percentile8(band, 0.9);
  s->far_contrast = hi + lo > 0 ? (hi - lo) / (hi + lo) : 0;
}

// Rain streaks at kHogWidth: thin bright lines leaning like the rain. The
// same count for the mirrored lean measures vertical structure (window
// edges, poles), which responds to both. Returns the kHogWidth gray frame.
cv::Mat MeasureSlantedStreaks(const cv::Mat& src, double aspect, SceneSignals* s) {
  cv::Mat src_gray, g640;
  cv::cvtColor(src, src_gray, cv::COLOR_BGR2GRAY);
  const int h640 = static_cast<int>(std::lround(kHogWidth * aspect));
  cv::resize(src_gray, g640, cv::Size(kHogWidth, h640), 0, 0, cv::INTER_AREA);
  cv::Mat opened, tophat;
  cv::morphologyEx(g640, opened, cv::MORPH_OPEN,
                   cv::getStructuringElement(cv::MORPH_RECT, cv::Size(5, 1)));
  cv::subtract(g640, opened, tophat);
  auto lean = [](int dir) {
    cv::Mat k = cv::Mat::zeros(11, 3, CV_8U);
    for (int y = 0; y < 11; ++y) {
      int x = std::clamp(1 + static_cast<int>(std::lround(-0.25 * dir * (y - 5))), 0, 2);
      k.at<uchar>(y, x) = 1;
    }
    return k;
  };
  cv::Mat a, b;
  cv::erode(tophat, a, lean(1));
  cv::erode(tophat, b, lean(-1));
  const double area = static_cast<double>(tophat.total());
  s->streaks_slant = cv::countNonZero(a > 4) / area;
  s->streaks_mirror = cv::countNonZero(b > 4) / area;
  return g640;
}

// The hand-set weather scores of earlier versions, kept as signals for
// `--signals` and as inputs of the weather model.
void ScoreHandSetCues(SceneSignals* s) {
  // Rain: streaks leaning one way, either way (vertical structure leans both
  // ways and cancels out).
  const double streaks = std::abs(s->streaks_slant - s->streaks_mirror);
  s->rain_score = (streaks - 0.006) / 0.0015;
  // Fog: a desaturated sky (blue in clear weather) and a bright dark channel
  // (airlight added everywhere).
  s->fog_score = (0.125 - s->sky_saturation) / 0.04 + 0.5 * (s->dark_channel - 0.40) / 0.08;
  // Urban: the sides above the horizon are not sky (buildings), unless green
  // (trees along a rural road or a freeway).
  s->urban_score = (s->side_structure - 0.06) / 0.02 - 60 * s->side_green;
}

// Vehicles, lanes and pedestrians, on the kHogWidth frame (`g640` gray, `src`
// the decoded colour frame) with `cam` scaled to it from the work frame.
void CountOnTheRoad(const cv::Mat& src, const cv::Mat& g640, const WorkFrame& w, Camera cam,
                    const LocalSceneAnalyzerOptions& options, FrameSignals* fs) {
  SceneSignals* s = &fs->scene;
  cam.f_px *= static_cast<double>(g640.cols) / w.gray.cols;
  cam.horizon *= static_cast<double>(g640.rows) / w.gray.rows;
  const bool urban = ClassifyRoad(*s) == RoadType::kUrban;
  // Vehicles within what the fog lets the camera see, on the road: up to two
  // lanes aside on a highway, one downtown.
  const double max_d = std::min(150.0, 0.9 * FittedVisibilityM(*s));
  const double max_lat = urban ? 5.0 : 2.2 * kLaneWidthM;
  const VehicleCount vc = CountVehicles(g640, cam, w.airlight, max_d, max_lat);
  fs->vehicles = vc.vehicles;
  s->vehicle_blobs = vc.blobs;
  s->road_luma = vc.road_luma;
  cv::Mat bgr640;
  cv::resize(src, bgr640, g640.size(), 0, 0, cv::INTER_AREA);
  const LaneCount lc = CountLanes(g640, bgr640, cam, s->haze_beta);
  s->marking_lines = lc.markings;
  fs->lanes = lc.lanes;
  if (options.detect_pedestrians && urban) {
    cv::Mat big = src;
    if (src.cols != kHogWidth) {
      const double aspect = static_cast<double>(src.rows) / src.cols;
      cv::resize(src, big, cv::Size(kHogWidth, static_cast<int>(std::lround(kHogWidth * aspect))),
                 0, 0, src.cols > kHogWidth ? cv::INTER_AREA : cv::INTER_LINEAR);
    }
    fs->pedestrians = CountPedestrians(big, s->horizon_frac);
  }
}

}  // namespace

Result<FrameSignals> ExtractFrameSignals(const std::string& image,
                                         const LocalSceneAnalyzerOptions& options) {
  Result<DecodedImage> dec = DecodeFrame(image, kHogWidth, kMinSide);
  if (!dec.ok()) return dec.status();
  FrameSignals fs;
  SceneSignals* s = &fs.scene;
  s->width = dec->source_width;
  s->height = dec->source_height;
  s->truncated = dec->header.truncated;
  const cv::Mat& src = dec->bgr;
  const double aspect = static_cast<double>(src.rows) / src.cols;
  if (aspect < 0.2 || aspect > 2.0) {
    return Status::InvalidArgument("image is " + std::to_string(src.cols) + "x" +
                                   std::to_string(src.rows) +
                                   "; its aspect ratio is not a camera frame's");
  }
  const int W = kWorkWidth, H = std::max(kMinSide, static_cast<int>(std::lround(W * aspect)));
  const WorkFrame w = MeasurePhotometry(src, H, s);

  // Geometry: horizon from the lane lines when they agree, else the default.
  Camera cam;
  cam.height_m = options.camera_height_m;
  cam.f_px = (W / 2.0) / std::tan(options.horizontal_fov_deg * CV_PI / 360);
  cam.horizon = options.horizon_frac * H;
  LaneResult lanes = FindLaneMarkings(w.gray, cam.horizon);
  if (lanes.vanishing_row && *lanes.vanishing_row > 0.3 * H && *lanes.vanishing_row < 0.7 * H) {
    cam.horizon = *lanes.vanishing_row;
  }
  s->horizon_frac = cam.horizon / H;
  s->marking_lines = lanes.marking_lines;

  // The fit uses the unfiltered minimum: the patch minimum would shift rows
  // towards the camera and bias beta low near the horizon.
  HazeFit haze = FitHaze(w.min_rgb, w.airlight, cam);
  s->haze_beta = haze.beta;
  fs.haze_rows = haze.rows;

  const int yh = std::clamp(static_cast<int>(cam.horizon), 8, H - 8);
  MeasureAboveHorizon(w, yh, s);
  MeasureWetRoad(w, yh, s);
  MeasureHalos(w, s);
  MeasureFarContrast(w, yh, s);
  MeasureWhiteGround(w, s);
  const cv::Mat g640 = MeasureSlantedStreaks(src, aspect, s);
  ScoreHandSetCues(s);
  if (!s->featureless) CountOnTheRoad(src, g640, w, cam, options, &fs);
  return fs;
}

}  // namespace scadas::vision
