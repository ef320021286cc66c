// Decoding a camera frame for the memory's descriptors. Private to memory/.
#pragma once

#include <opencv2/core.hpp>
#include <optional>
#include <string>

namespace scadas::memory {

// The frame as BGR, or nullopt when it does not decode (OpenCV throws on some
// corrupt inputs; that is "no frame", not an error) or is smaller than
// min_width x min_height (too small to say anything).
//
// With half_size_from, a JPEG whose half-size decode is at least that big is
// decoded at half size (libjpeg scales in its IDCT): half the decoding time
// of a 640x360 frame, which was most of a memory lookup (README: memory
// bench). After area averaging to the descriptor's size it is the same
// descriptor: cosine >= 0.9996 against the full decode on rendered frames of
// both scenarios, every weather, day and night.
std::optional<cv::Mat> DecodeFrame(const std::string& encoded, int min_width, int min_height,
                                   std::optional<cv::Size> half_size_from = std::nullopt);

}  // namespace scadas::memory
