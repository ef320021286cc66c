// What a rendered camera frame hands back: the image as JPEG and the ground
// truth of what was drawn (SceneFacts and the "truth" JSON).
//
// Private to scadas_sim.
#pragma once

#include <opencv2/core.hpp>
#include <string>

#include "scadas/core/status.hpp"
#include "scadas/sim/camera_renderer.hpp"

namespace scadas::render {

// The albedo-and-light image (float BGR, 0..255) as a JPEG of `quality`.
Result<std::string> EncodeJpeg(const cv::Mat3f& img, int quality);

// Fills f's fog_beta, facts and truth for view v as drawn with options o.
void DescribeGroundTruth(const CameraView& v, const RenderOptions& o, bool urban, Weather weather,
                         double beta, RenderedFrame* f);

}  // namespace scadas::render
