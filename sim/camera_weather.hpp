// The weather on a camera frame, applied after the light: the wet road's
// mirror image, fog by pixel depth, and rain in front of everything (spray,
// drops on the glass, sometimes streaks, the water film's blur).
//
// Private to scadas_sim.
#pragma once

#include <opencv2/core.hpp>
#include <random>

#include "camera_geometry.hpp"

namespace scadas::render {

// Wet road: the water film mirrors what stands on the road about its contact
// row (the sky about the horizon, a vehicle about its bottom edge), strongest
// at grazing angles near the horizon (Fresnel), smeared along the columns by
// the film's ripples.
void MirrorOnWetRoad(const Camera& c, const Layout& l, cv::Mat3f& img, const cv::Mat1f& depth);

// Fog: I = J·t + A·(1 - t), t = exp(-β·d). The sky is the airlight in fog
// and rain (overcast); in clear weather it keeps its gradient.
void ApplyFog(const cv::Mat1f& depth, double beta, const cv::Vec3f& airlight, bool clear_sky,
              cv::Mat3f& img);

// Night fog is lit: street lamps and headlights scatter in the droplets, so
// the veil glows, sodium-orange or white, from a dim to a bright glow (one
// draw from `rng`).
cv::Vec3f NightFogAirlight(std::mt19937& rng);

// Halos: the light of the emissive sources (`lights`, the frame's lit
// windows and lamps alone) scattered forward around them, wider and
// stronger as the fog thickens (`beta`, 1/m).
void AddHalos(const cv::Mat3f& lights, double beta, cv::Mat3f& img);

// Rain: spray always; drops on the glass and a water film (blur) unless the
// wipers have just swept; streaks only in some frames (in a heavy downpour,
// or lit by the sun or headlights).
void DrawRain(const Camera& c, const CameraView& v, const cv::Vec3f& mist, std::mt19937& rng,
              cv::Mat3f& img);

// Snow on the road: packed white over the lanes but for two dark wheel
// tracks in each (the ground beside the road is the palette's, white).
void CoverRoadWithSnow(const Camera& c, const Layout& l, int lanes, cv::Mat3f& img,
                       cv::Mat1f& depth);

// Falling snow in front of everything: soft white flakes, bigger and fewer
// near the lens, dimmer at night away from the headlights.
void DrawSnowfall(const Camera& c, bool night, std::mt19937& rng, cv::Mat3f& img);

}  // namespace scadas::render
