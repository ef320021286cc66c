// Decoding a camera frame for the memory's descriptors. Private to memory/.
#pragma once

#include <opencv2/core.hpp>
#include <optional>
#include <string>

namespace scadas::memory {

// The frame as BGR, or nullopt when it does not decode (OpenCV throws on some
// corrupt inputs; that is "no frame", not an error) or is smaller than
// min_width x min_height (too small to say anything).
std::optional<cv::Mat> DecodeFrame(const std::string& encoded, int min_width, int min_height);

}  // namespace scadas::memory
