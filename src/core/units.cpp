#include "scadas/core/units.hpp"

#include <cmath>
#include <cstdio>

namespace scadas {
namespace {

// A limit stored to 0.1 mph is off its unit's whole value by at most
// 0.05 mph = 0.08 km/h; anything closer than this to a step is on the step.
constexpr double kOnStepTolerance = 0.1;

bool IsWhole(double v) { return std::abs(v - std::round(v)) < kOnStepTolerance; }

}  // namespace

double InUnits(double mph, Units units) { return units == Units::kMetric ? mph * kKmhPerMph : mph; }

double FromUnits(double value, Units units) {
  return units == Units::kMetric ? value / kKmhPerMph : value;
}

const char* UnitName(Units units) { return units == Units::kMetric ? "km/h" : "MPH"; }

std::string FormatSpeed(double mph, Units units) {
  return std::to_string(std::lround(InUnits(mph, units))) + " " + UnitName(units);
}

std::string FormatLimit(double mph, Units units) {
  Units other = units == Units::kMetric ? Units::kImperial : Units::kMetric;
  double mine = InUnits(mph, units);
  if (IsWhole(mine) || !IsWhole(InUnits(mph, other))) return FormatSpeed(mph, units);
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.1f", mine);
  return FormatSpeed(mph, other) + " (" + buf + " " + UnitName(units) + ")";
}

double FloorToStep(double mph, double step, Units units) {
  double v = InUnits(mph, units) / step;
  double steps = std::floor(v + kOnStepTolerance / step);
  return FromUnits(steps * step, units);
}

double RoundToWhole(double mph, Units units) {
  return FromUnits(std::round(InUnits(mph, units)), units);
}

bool SameSpeed(double a_mph, double b_mph, Units units) {
  return std::abs(InUnits(a_mph, units) - InUnits(b_mph, units)) < kOnStepTolerance;
}

}  // namespace scadas
