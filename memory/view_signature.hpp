// The view signature: what a camera frame says about the conditions, apart
// from the layout of the scene. Private to memory/.
//
// The agent may skip the vision call on a revisit (issue 6) only when the
// frame shows the same conditions as a stored scene at the same place: the
// stored facts are then reused instead of asking vision again. The embedding's
// image descriptor cannot decide that: it also moves with the lane the car is
// in and the traffic ahead, while a change of fog density barely moves it. The
// signature keeps only global photometric statistics that weather, light and
// fog density change (brightness and contrast by band, saturation, the dark
// channel that fog lifts, edge density, sky colour).
#pragma once

#include <opencv2/core.hpp>
#include <optional>
#include <string>
#include <vector>

namespace scadas::memory {

// Bumped whenever the signature's features change; stored signatures of
// another version are not compared (the scene is read by vision again).
// Not bumped when the signature moved to the descriptor's half-size decode:
// that moves it by at most 0.16 of a tolerance (memory_view_test), and a bump
// would make every stored place look with vision once more.
inline constexpr int kViewSignatureVersion = 1;

// Nullopt when the frame does not decode (DecodeForFeatures) or is smaller
// than 16x9 (too small to say anything).
std::optional<std::vector<float>> ViewSignature(const std::string& encoded);
// The same of a decoded BGR image of at least 16x9 pixels.
std::vector<float> ViewSignatureOf(const cv::Mat& bgr);

// The largest per-feature difference in units of that feature's tolerance:
// <= 1 means "the same conditions as far as the camera can tell".
double ViewDistance(const std::vector<float>& a, const std::vector<float>& b);

}  // namespace scadas::memory
