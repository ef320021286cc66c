// Units a person sees and hears. The code and the JSON contract work in mph;
// --units metric changes what is spoken and shown, and the steps speeds are
// proposed in: a metric driver is offered multiples of 5 km/h, carried in mph
// exactly (km/h / 1.609344, not rounded), so the readback gives back the very
// km/h value that was proposed.
#pragma once

#include <string>

namespace scadas {

enum class Units { kImperial, kMetric };

constexpr double kKmhPerMph = 1.609344;
// One mph in m/s: SUMO and TraCI speak m/s.
constexpr double kMpsPerMph = 0.44704;

// The value a driver in `units` reads for `mph` (mph or km/h), and back.
double InUnits(double mph, Units units);
double FromUnits(double value, Units units);

// "MPH" or "km/h".
const char* UnitName(Units units);

// "40 MPH" or "64 km/h" (rounded to a whole number).
std::string FormatSpeed(double mph, Units units);

// A posted limit as the driver reads it: "35 MPH", "70 km/h"; a limit that
// is whole in the other unit only (a km/h-posted road for an imperial driver)
// is said in both, "70 km/h (43.5 MPH)", so no rounding makes it sound higher.
std::string FormatLimit(double mph, Units units);

// The highest multiple of `step` (in `units`) at or below `mph`, in mph; a
// value within a hair of a multiple counts as on it (limits arrive rounded to
// 0.1 mph, so 30 km/h comes as 18.6 mph = 29.93 km/h and is still 30).
double FloorToStep(double mph, double step, Units units);

// The nearest whole value in `units`, in mph (exact: 70 km/h -> 43.4959... mph).
double RoundToWhole(double mph, Units units);

// True when two speeds are the same to a driver in `units` (within 0.1 of
// the unit: what separates a stored limit from the whole value it stands for).
bool SameSpeed(double a_mph, double b_mph, Units units);

}  // namespace scadas
