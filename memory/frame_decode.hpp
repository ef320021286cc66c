// Decoding a camera frame for the memory's descriptors. Private to memory/.
#pragma once

#include <opencv2/core.hpp>
#include <optional>
#include <string>

namespace scadas::memory {

// The frame as BGR, or nullopt when it does not decode (OpenCV throws on some
// corrupt inputs; that is "no frame", not an error). The image descriptor
// and the view signature are both taken from this one decode.
//
// A JPEG whose half-size decode is at least 160x120 (the descriptor's working
// size) is decoded at half size (libjpeg scales in its IDCT): half the
// decoding time of a 640x360 frame, which was most of a memory lookup
// (README: memory bench). After area averaging to the features' sizes it
// makes the same features: descriptor cosine >= 0.9996 against the full
// decode, view signatures within a sixth of a tolerance (memory_view_test),
// on rendered frames of both scenarios, every weather, day and night.
std::optional<cv::Mat> DecodeForFeatures(const std::string& encoded);

}  // namespace scadas::memory
