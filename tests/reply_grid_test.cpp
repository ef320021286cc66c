// Every speed reply against its proposal (issue 15 item 6): the local
// backend's replies generated over a grid of conditions, limits (km/h-posted
// roads too) and both unit systems. Each reply must state the value proposed,
// in a whole 5-step of the driver's unit, with a reason that does not
// contradict it; confirming it must set exactly that value and read it back.
#include <gtest/gtest.h>

#include <cmath>
#include <regex>
#include <sstream>

#include "scadas/agent/agent.hpp"
#include "scadas/backends/local/local_modules.hpp"
#include "scadas/sim/virtual_vehicle.hpp"
#include "test_fixtures.hpp"

namespace scadas {
namespace {

struct Road {
  std::string name;
  double limit_mph;  // as telemetry carries it
};

// mph-posted roads, and km/h-posted ones as the SUMO bridge reads them
// (m/s to mph, rounded to 0.1 mph): 70 km/h is 43.5 mph.
std::vector<Road> Roads() {
  std::vector<Road> out;
  for (double mph : {25, 35, 45, 55, 65}) out.push_back({std::to_string(int(mph)) + " mph", mph});
  for (double kmh : {30, 50, 70, 90, 100, 130}) {
    out.push_back({std::to_string(int(kmh)) + " km/h", std::round(kmh / kKmhPerMph * 10) / 10});
  }
  return out;
}

// Every "<n> MPH" / "<n> km/h" a reply says, as (value, unit).
std::vector<std::pair<double, std::string>> SpeedsSaid(const std::string& text) {
  static const std::regex kSpeed(R"((\d+(?:\.\d+)?) (MPH|km/h)(?! steps))");
  std::vector<std::pair<double, std::string>> out;
  for (auto it = std::sregex_iterator(text.begin(), text.end(), kSpeed);
       it != std::sregex_iterator(); ++it) {
    out.emplace_back(std::stod((*it)[1]), (*it)[2]);
  }
  return out;
}

// What is wrong with one recommendation reply ("" when nothing is).
std::string Check(const TurnTrace& t, Units u, double limit_mph) {
  const std::string& text = t.response;
  double said_limit = std::round(InUnits(limit_mph, u));
  double proposed = 0;
  std::string value;
  if (t.proposal) {
    if (t.proposal->name != "set_speed") return "proposed " + t.proposal->name;
    proposed = t.proposal->arguments["speed"].get<double>();
    value = FormatSpeed(proposed, u);
    if (text.find("I recommend " + value + ":") == std::string::npos) {
      return "does not state the proposed " + value;
    }
  } else {
    // Nothing proposed: the set speed already fits, and the reply says which.
    static const std::regex kFits(R"(Your set speed of (\d+) (MPH|km/h) already fits)");
    std::smatch m;
    if (!std::regex_search(text, m, kFits)) return "neither proposes nor says the speed fits";
    proposed = *t.telemetry.set_speed_mph;
    value = FormatSpeed(proposed, u);
    if (m[1].str() + " " + m[2].str() != value) return "says a set speed that is not the car's";
  }
  double shown = InUnits(proposed, u);
  if (std::abs(shown - std::round(shown / 5) * 5) > 1e-9) {
    return value + " is not a whole 5 " + UnitName(u) + " step (" + std::to_string(shown) + ")";
  }
  if (shown > InUnits(limit_mph, u) + 0.1) return value + " is above the limit";
  // Every speed said in the driver's unit is the proposal or the limit; the
  // other unit only names the limit as posted.
  for (const auto& [n, unit] : SpeedsSaid(text)) {
    if (unit == UnitName(u)) {
      bool limit = n == said_limit || std::abs(n - InUnits(limit_mph, u)) < 0.05;
      if (n != std::round(shown) && !limit) return "says " + std::to_string(n) + " " + unit;
    } else if (std::abs(n - std::round(InUnits(limit_mph, u == Units::kMetric ? Units::kImperial
                                                                              : Units::kMetric))) >
               0.5) {
      return "says " + std::to_string(n) + " " + unit + ", which is not the limit";
    }
  }
  // The reason may call the limit safe only when the limit is what it proposes.
  bool at_limit = SameSpeed(proposed, limit_mph, u);
  if (text.find("is safe") != std::string::npos && !at_limit) {
    return "calls the limit safe but proposes " + value;
  }
  // Below the limit, the reply says why.
  if (!at_limit) {
    bool why = false;
    for (const char* w : {"rounded down", "visibility", "wet", "traffic", "pedestrians",
                          "headlights", "can't see", "can see"}) {
      why |= text.find(w) != std::string::npos;
    }
    if (!why) return "proposes " + value + " below the limit without saying why";
  }
  return "";
}

TEST(ReplyGrid, EverySpeedReplyStatesItsProposalInAStepOfItsUnitWithAReasonThatFits) {
  int replies = 0, confirmed = 0, failures = 0;
  std::ostringstream first;
  auto fail = [&](const std::string& what) {
    if (failures++ < 8) first << what << "\n";
  };
  for (Units u : {Units::kImperial, Units::kMetric}) {
    for (const Road& road : Roads()) {
      RoadType type = road.limit_mph >= 50 ? RoadType::kHighway : RoadType::kUrban;
      for (Weather w : {Weather::kClear, Weather::kRain, Weather::kFog}) {
        for (double vis : {30.0, 60.0, 150.0, 400.0, 1000.0}) {
          for (Light light : {Light::kDay, Light::kNight}) {
            for (Traffic traffic : {Traffic::kLight, Traffic::kHeavy}) {
              for (int pedestrians : {0, 2}) {
                SceneFacts s;
                s.road_type = type;
                s.weather = w;
                s.visibility_m = vis;
                s.light = light;
                s.traffic = traffic;
                s.pedestrians = pedestrians;
                Telemetry t = testing::DowntownTelemetry();
                t.road_type = type;
                t.speed_limit_mph = road.limit_mph;
                t.set_speed_mph = 3;  // never what the policy proposes
                VirtualVehicle car(t);
                AgentOptions o;
                o.units = u;
                Agent agent(MakeLocalModules(), &car, nullptr, o);
                std::ostringstream where;
                where << UnitName(u) << " driver, " << road.name << ", " << ToString(w) << " "
                      << vis << " m, " << ToString(light) << ", traffic " << ToString(traffic)
                      << ", " << pedestrians << " pedestrians: ";
                TurnTrace rec = agent.RunTurn(
                    {"could you recommend a safe speed for this road", s, std::nullopt});
                ++replies;
                if (std::string bad = Check(rec, u, road.limit_mph); !bad.empty()) {
                  fail(where.str() + bad + "\n    \"" + rec.response + "\"");
                  continue;
                }
                if (!rec.proposal) {
                  fail(where.str() + "no proposal from a set speed of 3");
                  continue;
                }
                // Confirmed, it is set exactly and read back as said.
                double proposed = rec.proposal->arguments["speed"].get<double>();
                TurnTrace yes = agent.RunTurn({"yes", s, std::nullopt});
                ++confirmed;
                Result<Telemetry> now = car.ReadTelemetry();
                if (!yes.command || !yes.command->ok || !now.ok() || !now->set_speed_mph ||
                    *now->set_speed_mph != proposed) {
                  fail(where.str() + "confirming did not set " + FormatSpeed(proposed, u));
                  continue;
                }
                if (yes.response != "Speed has been set to " + FormatSpeed(proposed, u) + ".") {
                  fail(where.str() + "readback \"" + yes.response + "\"");
                }
                // Asked again at that set speed: it already fits, and says so.
                TurnTrace again = agent.RunTurn(
                    {"could you recommend a safe speed for this road", s, std::nullopt});
                ++replies;
                if (std::string bad = Check(again, u, road.limit_mph); !bad.empty()) {
                  fail(where.str() + "(set) " + bad + "\n    \"" + again.response + "\"");
                }
              }
            }
          }
        }
      }
    }
  }
  std::cout << "[ figures  ] " << replies << " replies, " << confirmed << " confirmed\n";
  EXPECT_EQ(failures, 0) << failures << " replies fail, the first:\n" << first.str();
  EXPECT_GT(confirmed, 2000);
}

}  // namespace
}  // namespace scadas
