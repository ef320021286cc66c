// CameraRenderer: a synthetic front-camera frame of the ego's view.
//
// SUMO renders no camera, so the simulator bridge draws one from the ego's
// state (road type, lanes, vehicles ahead, buildings) with physically modelled
// weather: fog as Koschmieder's law, I = J·t + A·(1 - t) with transmission
// t = exp(-β·d) per pixel depth d and visibility 3.912/β; rain as a darker
// wet road that mirrors the sky and vehicles, spray behind vehicles, drops on
// the windscreen, a blurring water film, and streaks in only some frames;
// night as low ambient light with headlight reach.
// The frame comes with the ground truth it was drawn from, so vision and
// memory tests can score themselves against it.
//
// Plain structs in, JPEG bytes out: no OpenCV type crosses this header.
// Rendering is deterministic for a given CameraView (the seed drives every
// random choice: colours, rain streaks, windows). Thread-safe: no shared state.
#pragma once

#include <cstdint>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "scadas/core/scene.hpp"
#include "scadas/core/status.hpp"

namespace scadas {

// A vehicle in front of the camera, in the ego's frame.
struct CameraVehicle {
  double distance_m = 30;  // longitudinal distance from the camera to its rear
  double lateral_m = 0;    // lateral offset of its centre from the ego lane centre, + = left
  double width_m = 1.8;
  double height_m = 1.5;
  bool truck = false;  // drawn taller and wider (width/height ignored)
};

// What the camera sees; everything the renderer draws comes from here.
struct CameraView {
  RoadType road_type = RoadType::kHighway;  // kUnknown is drawn as urban
  int lanes = 3;                            // lanes in our direction, >= 1
  int ego_lane = 0;                         // 0 = rightmost (SUMO's numbering)
  std::vector<CameraVehicle> vehicles;      // any order; behind-camera ones are skipped
  bool buildings = false;                   // downtown blocks beside the road
  Weather weather = Weather::kClear;        // kUnknown is drawn as clear
  // Fog/haze extinction coefficient β in 1/m; visibility = 3.912/β.
  // <= 0 picks the weather's default (clear 0.0039 = 1000 m, rain 0.013 = 300 m,
  // fog 0.065 = 60 m).
  double fog_beta = 0;
  bool night = false;
  std::uint32_t seed = 1;
};

struct RenderOptions {
  int width = 640;
  int height = 360;
  int jpeg_quality = 85;  // 1..100
};

struct RenderedFrame {
  std::string jpeg;     // encoded image
  SceneFacts facts;     // the ground truth as drawn
  double fog_beta = 0;  // the β actually used
  // {"facts": SceneFacts, "fog_beta", "visibility_m", "night", "lanes",
  //  "ego_lane", "vehicles": [{"distance_m","lateral_m","truck","visible"}],
  //  "width", "height"}
  nlohmann::json truth;
};

// The default β for a weather (see CameraView::fog_beta).
double DefaultFogBeta(Weather w);
// Meteorological visibility for β: 3.912/β (the 2 % contrast threshold).
double VisibilityFromBeta(double beta);

// Camera geometry shared by the renderer and its tests: a pinhole camera
// `kCameraHeightM` above a flat road, looking straight ahead; the horizon row
// is at `HorizonRow(height)` and a ground point `d` metres ahead is drawn on
// row HorizonRow + FocalPx(width)·kCameraHeightM/d.
constexpr double kCameraHeightM = 1.3;
double FocalPx(int width);
double HorizonRow(int height);
// Vehicles farther than this are not drawn (they would be sub-pixel).
constexpr double kMaxDrawDistanceM = 400;

// Draws the frame. kInvalidArgument for impossible views (no lanes, ego lane
// outside 0..lanes-1, bad image size); kInternal if JPEG encoding fails.
// Ground truth: vehicles_ahead counts the vehicles drawn within 150 m that
// the weather leaves visible (closer than the visibility); traffic follows
// from it (light 0-1, moderate 2-4, heavy 5+).
Result<RenderedFrame> RenderCameraFrame(const CameraView& view, const RenderOptions& options = {});

}  // namespace scadas

namespace scadas {

// A frame of a scenario without SUMO: the ego's state and view at frame
// `index` of `scenario` ("highway" or "downtown"), deterministic in
// (scenario, weather, night, index). Frames walk along the scenario's loop
// (the same edge ids as the SUMO scenario) so consecutive frames show
// different places and traffic, and the loop repeats every 24 frames so a
// sequence revisits places. Weather kUnknown means "mixed": clear, rain, fog
// and a clear night in turn, with fog visibility varying 40..150 m.
struct SyntheticFrame {
  CameraView view;
  Telemetry ego;
};
Result<SyntheticFrame> SyntheticScenarioFrame(const std::string& scenario, Weather weather,
                                              bool night, int index);

}  // namespace scadas
