// Training data for the weather model (`scadas vision train`): the signals of
// labelled frames, and photometric jitter so that a model fitted on rendered
// frames does not learn the renderer's exact palette.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "scadas/core/status.hpp"
#include "scadas/vision/vision_eval.hpp"
#include "scadas/vision/weather_model.hpp"

namespace scadas::vision {

// A changed copy of an encoded frame, deterministic in `seed`: exposure,
// gamma, contrast, white balance, saturation, a slight blur or sensor noise,
// a crop of up to 12 % and a JPEG quality of 50-95. What a different camera
// would have made of the same scene.
Result<std::string> JitterFrame(const std::string& encoded, std::uint32_t seed);

// One sample per frame with a weather label (and `jitter_copies` jittered
// copies each, seeds from `seed`), weights `weight`. Frames the analyser
// rejects are skipped; `skipped` counts them.
std::vector<WeatherSample> SamplesFromFrames(const std::vector<LabelledFrame>& frames,
                                             const std::string& source, int jitter_copies,
                                             double weight, std::uint32_t seed, int* skipped);

}  // namespace scadas::vision
