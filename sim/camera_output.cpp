// The JPEG and the ground truth of a rendered frame (see camera_output.hpp).
#include "camera_output.hpp"

#include <algorithm>
#include <cmath>
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>
#include <vector>

namespace scadas::render {
namespace {

constexpr double kTruthRangeM = 150;

Traffic TrafficFromCount(int n) {
  if (n <= 1) return Traffic::kLight;
  if (n <= 4) return Traffic::kModerate;
  return Traffic::kHeavy;
}

}  // namespace

Result<std::string> EncodeJpeg(const cv::Mat3f& img, int quality) {
  cv::Mat out;
  img.convertTo(out, CV_8UC3);
  std::vector<uchar> buf;
  if (!cv::imencode(".jpg", out, buf, {cv::IMWRITE_JPEG_QUALITY, quality})) {
    return Status::Internal("JPEG encoding failed");
  }
  return std::string(buf.begin(), buf.end());
}

void DescribeGroundTruth(const CameraView& v, const RenderOptions& o, bool urban, Weather weather,
                         double beta, RenderedFrame* f) {
  f->fog_beta = beta;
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
  f->facts.road_type = urban ? RoadType::kUrban : RoadType::kHighway;
  f->facts.weather = weather;
  f->facts.visibility_m = std::round(visibility * 10) / 10;
  f->facts.light = v.night ? Light::kNight : Light::kDay;
  f->facts.traffic = TrafficFromCount(seen);
  f->facts.lanes = v.lanes;
  f->facts.lane_markings = true;
  f->facts.vehicles_ahead = seen;
  f->truth = {{"facts", f->facts},        {"fog_beta", beta},     {"visibility_m", visibility},
              {"night", v.night},         {"lanes", v.lanes},     {"ego_lane", v.ego_lane},
              {"buildings", v.buildings}, {"vehicles", vehicles}, {"seed", v.seed},
              {"width", o.width},         {"height", o.height}};
}

}  // namespace scadas::render
