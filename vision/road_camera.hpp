// The flat-road camera model the analyser's measurements share (private to
// scadas_vision).
#pragma once

namespace scadas::vision {

// The analyser works on a 320 px wide copy of the frame; lanes, vehicles,
// slanted rain and people need the 640 px one.
inline constexpr int kWorkWidth = 320;
inline constexpr int kHogWidth = 640;

// Camera model: a flat road seen from `height_m` with focal `f_px`; row y
// below the horizon row yh is at distance h*f/(y-yh).
struct Camera {
  double height_m = 1.4;
  double f_px = 277;  // at kWorkWidth
  double horizon = 90;
  double Distance(double y) const { return y > horizon ? height_m * f_px / (y - horizon) : 1e9; }
  // Pixels per metre, across the image, at a road row.
  double PxPerMetre(double y) const { return y > horizon ? (y - horizon) / height_m : 0; }
};

}  // namespace scadas::vision
