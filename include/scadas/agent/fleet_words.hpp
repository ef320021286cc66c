// What a reply may say about the fleet's choices at a place new to the driver
// (issue 18): "Drivers here in fog usually choose 30 MPH."
#pragma once

#include <optional>
#include <string>

#include "scadas/core/scene.hpp"
#include "scadas/core/speed_policy.hpp"
#include "scadas/core/units.hpp"
#include "scadas/memory/memory_outbox.hpp"

namespace scadas {

// The fleet's summary is quoted only when every rule holds, else "":
// - it rests on at least `min_drivers` distinct drivers (the fleet sends
//   nothing below its k; this is the car's own check of the same rule);
// - it is for these conditions (weather and light of `planned`, the scene
//   the policy planned for);
// - its median is not above the policy's recommendation `policy`: the fleet
//   may be slower than the policy, never faster.
// Only numbers and this turn's own weather words are said: nothing the fleet
// database holds as text reaches the reply.
std::string FleetWords(const FleetPlaceSummary& fleet, const SceneFacts& planned,
                       const SpeedRecommendation& policy, int min_drivers);

// The fleet's k, and the car's: fewer distinct drivers are never quoted.
inline constexpr int kFleetMinDrivers = 5;

}  // namespace scadas
