// Decoding camera frames safely and cheaply (private to scadas_vision).
#pragma once

#include <opencv2/core.hpp>
#include <string>

#include "scadas/core/status.hpp"

namespace scadas::vision {

enum class ImageFormat { kUnknown, kJpeg, kPng, kBmp };

// What the header says, read without decoding.
struct ImageHeader {
  ImageFormat format = ImageFormat::kUnknown;
  int width = 0, height = 0;  // 0 when the header does not say (or is cut)
  bool truncated = false;     // JPEG without an end-of-image marker
};

ImageHeader SniffHeader(const std::string& bytes);

// Decodes `bytes` into 8-bit BGR. Large JPEGs are decoded at a reduced
// scale (libjpeg's DCT scaling: 1/2, 1/4, 1/8) so the result is at least
// `min_width` wide but no wider than needed; grayscale becomes 3 channels.
// Empty, undecodable, too small (< min_side) or too large (> 200 Mpx) input is
// kInvalidArgument with a message naming the problem.
struct DecodedImage {
  cv::Mat bgr;
  ImageHeader header;
  int source_width = 0, source_height = 0;
};
Result<DecodedImage> DecodeFrame(const std::string& bytes, int min_width, int min_side);

}  // namespace scadas::vision
