// Decoding camera frames safely and cheaply (private to scadas_vision).
#pragma once

#include <opencv2/core.hpp>
#include <string>

#include "scadas/core/image_header.hpp"
#include "scadas/core/status.hpp"

namespace scadas::vision {

// Decodes `bytes` into 8-bit BGR. Large JPEGs are decoded at a reduced
// scale (libjpeg's DCT scaling: 1/2, 1/4, 1/8) so the result is at least
// `min_width` wide but no wider than needed; grayscale becomes 3 channels.
// Empty, undecodable, too small (< min_side) or too large (CheckImagePixels) input is
// kInvalidArgument with a message naming the problem.
struct DecodedImage {
  cv::Mat bgr;
  ImageHeader header;
  int source_width = 0, source_height = 0;
};
Result<DecodedImage> DecodeFrame(const std::string& bytes, int min_width, int min_side);

}  // namespace scadas::vision
