// Private to eval/: what the two halves of section 2 (recorded sessions,
// laps of the scenarios) share.
#pragma once

#include <map>
#include <string>
#include <utility>
#include <vector>

#include "eval_context.hpp"
#include "scadas/core/turn_trace.hpp"

namespace scadas::eval {

// (place, weather) -> the speeds proposed there, in visit order.
using PlaceKey = std::pair<std::string, std::string>;
using PlaceVisits = std::map<PlaceKey, std::vector<double>>;

// "hw_north@500": the edge and the position rounded to the memory's
// same-place radius (kSamePlaceRadiusM).
std::string PlaceOf(const Telemetry& t);

// Adds the turn's proposed speed to `into` when it is a recommendation.
void AddRecommendation(const TurnTrace& t, PlaceVisits* into);

// max - min over the visits after the first (the first proposal at a place
// precedes any decision of the driver there); 0 with fewer than three visits.
double Spread(const std::vector<double>& mph);
std::string ListMph(const std::vector<double>& mph);

// The largest spread seen, per table row kind, for the section's summary.
struct WorstSpreads {
  std::map<std::string, std::pair<double, double>> by_kind;  // kind -> (memory on, off)
  void Add(const std::string& kind, double on, double off);
};

// The laps half: rendered frames of each scenario's loop through the vision
// module, memory on and off. Writes its table rows and CSV lines.
void LapRevisits(Ctx& c, std::ofstream& csv, WorstSpreads* worst);

}  // namespace scadas::eval
