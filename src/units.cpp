#include "scadas/units.hpp"

#include <cmath>

namespace scadas {

std::string FormatSpeed(double mph, Units units) {
  if (units == Units::kMetric) return std::to_string(std::lround(mph * kKmhPerMph)) + " km/h";
  return std::to_string(std::lround(mph)) + " MPH";
}

}  // namespace scadas
