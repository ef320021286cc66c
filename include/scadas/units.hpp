// Units a person sees and hears. The code works in mph (the JSON contract's
// unit); --units metric changes only what is spoken and shown.
#pragma once

#include <string>

namespace scadas {

enum class Units { kImperial, kMetric };

constexpr double kKmhPerMph = 1.609344;

// "40 MPH" or "64 km/h" (rounded to a whole number).
std::string FormatSpeed(double mph, Units units);

}  // namespace scadas
