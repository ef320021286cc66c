// The table of ADAS functions (see adas_functions.hpp). A new function is a
// new row here; the modules that read the table need no change unless the
// function moves a part of the car none of them moves yet.
#include "scadas/core/adas_functions.hpp"

#include <cmath>

namespace scadas {
namespace {

// JSON numbers as tools.json writes them: whole numbers without ".0".
nlohmann::json Number(double v) {
  if (std::floor(v) == v) return static_cast<long>(v);
  return v;
}

std::string Speed(const FunctionCall& c, Units u) {
  return FormatSpeed(c.arguments["speed"].get<double>(), u);
}
std::string Gap(const FunctionCall& c) { return std::to_string(c.arguments["gap"].get<int>()); }
bool Enabled(const FunctionCall& c) { return c.arguments["enabled"].get<bool>(); }

// The speed bound of the road: "90 is above the 40 allowed here" says more
// than the schema's absolute maximum.
Status SpeedWithinRoad(const FunctionCall& call, const Telemetry& t) {
  if (std::optional<double> speed = SpeedArgument(call); speed && *speed > MaxAllowedSpeedMph(t)) {
    return Status::OutOfRange(std::to_string(std::lround(*speed)) + " MPH is above the " +
                              std::to_string(std::lround(MaxAllowedSpeedMph(t))) +
                              " MPH allowed on this road");
  }
  return Status::Ok();
}

std::string Direction(const FunctionCall& c) { return c.arguments["direction"].get<std::string>(); }

// Lanes are numbered from 0 on the right (SUMO's numbering): there is none to
// the right of lane 0, and none to the left of the last one when the count is known.
Status LaneOnThatSide(const FunctionCall& call, const Telemetry& t) {
  const auto d = call.arguments.find("direction");
  if (d == call.arguments.end() || !d->is_string()) return Status::Ok();  // the schema says why
  if (*d == "right" && t.lane <= 0) return Status::OutOfRange("there is no lane to your right");
  if (*d == "left" && t.lanes && t.lane >= *t.lanes - 1) {
    return Status::OutOfRange("there is no lane to your left");
  }
  return Status::Ok();
}

std::vector<AdasFunctionSpec> MakeTable() {
  std::vector<AdasFunctionSpec> rows;

  AdasFunctionSpec speed;
  speed.name = "set_speed";
  speed.description =
      "Set the adaptive cruise control set speed, in miles per hour. Only after the driver "
      "confirmed the proposal.";
  speed.arguments = {
      {"speed", "number", "mph", 0, kAbsoluteMaxSpeedMph, {}, "Target speed in mph"}};
  speed.intent = Intent::kSetSpeed;
  speed.describe = [](const FunctionCall& c, Units u) { return "set the speed to " + Speed(c, u); };
  speed.done = [](const FunctionCall& c, Units u) {
    return "Speed has been set to " + Speed(c, u) + ".";
  };
  // The page says the speed as the replies do (FormatSpeed: "40 MPH", "70 km/h").
  speed.page_question = [](const FunctionCall& c, Units u) {
    return "Set speed to " + Speed(c, u) + "?";
  };
  speed.check_road = SpeedWithinRoad;
  speed.apply = [](const FunctionCall& c, Telemetry* t) {
    const double mph = c.arguments.at("speed").get<double>();
    t->set_speed_mph = mph;
    return nlohmann::json{{"set_speed_mph", mph}};
  };
  rows.push_back(std::move(speed));

  AdasFunctionSpec gap;
  gap.name = "set_following_distance";
  gap.description =
      "Set the adaptive cruise control following distance: 1 is the closest gap, 4 the farthest.";
  gap.arguments = {{"gap", "integer", "", 1, 4, {}, "Gap setting 1 (closest) .. 4 (farthest)"}};
  gap.intent = Intent::kSetFollowingDistance;
  gap.describe = [](const FunctionCall& c, Units) {
    return "set the following distance to " + Gap(c) + " of 4";
  };
  gap.done = [](const FunctionCall& c, Units) {
    return "Following distance has been set to " + Gap(c) + " of 4.";
  };
  gap.page_question = [](const FunctionCall& c, Units) {
    return "Set the following distance to " + Gap(c) + " of 4?";
  };
  gap.apply = [](const FunctionCall& c, Telemetry* t) {
    t->gap = c.arguments.at("gap").get<int>();
    return nlohmann::json{{"gap", t->gap}};
  };
  rows.push_back(std::move(gap));

  AdasFunctionSpec keeping;
  keeping.name = "set_lane_keeping";
  keeping.description = "Turn lane keeping assist on or off.";
  keeping.arguments = {
      {"enabled", "boolean", "", std::nullopt, std::nullopt, {}, "true to turn lane keeping on"}};
  keeping.intent = Intent::kSetLaneKeeping;
  keeping.describe = [](const FunctionCall& c, Units) {
    return std::string("turn lane keeping ") + (Enabled(c) ? "on" : "off");
  };
  keeping.done = [](const FunctionCall& c, Units) {
    return std::string("Lane keeping is now ") + (Enabled(c) ? "on." : "off.");
  };
  keeping.page_question = [](const FunctionCall& c, Units) {
    return std::string(Enabled(c) ? "Turn lane keeping on" : "Turn lane keeping off") + "?";
  };
  keeping.apply = [](const FunctionCall& c, Telemetry* t) {
    t->lane_keeping = c.arguments.at("enabled").get<bool>();
    return nlohmann::json{{"lane_keeping", t->lane_keeping}};
  };
  rows.push_back(std::move(keeping));

  AdasFunctionSpec lane;
  lane.name = "change_lane";
  lane.description =
      "Change to the next lane on the left or on the right, where there is one. Only after the "
      "driver confirmed the proposal.";
  lane.arguments = {{"direction",
                     "string",
                     "",
                     std::nullopt,
                     std::nullopt,
                     {{"left", {"left", "passing lane", "fast lane", "overtaking lane"}},
                      {"right", {"right", "slow lane", "slower lane"}}},
                     "Which lane: left or right of the current one"}};
  // No "switch lane" or "change lane": "switch lane centering off" is lane keeping.
  lane.request_words = {"left lane",         "right lane",       "lane to the left",
                        "lane to the right", "lane on the left", "lane on the right",
                        "lane to my left",   "lane to my right", "change lanes",
                        "switch lanes",      "lane change",      "move over",
                        "merge left",        "merge right",      "passing lane",
                        "fast lane",         "slow lane",        "slower lane",
                        "overtaking lane",   "left hand lane",   "right hand lane"};
  lane.clarify = "Which lane do you want, the one on your left or the one on your right?";
  lane.describe = [](const FunctionCall& c, Units) {
    return "move to the " + Direction(c) + " lane";
  };
  lane.done = [](const FunctionCall& c, Units) {
    return "Moving to the " + Direction(c) + " lane.";
  };
  lane.page_question = [](const FunctionCall& c, Units) {
    return "Move to the " + Direction(c) + " lane?";
  };
  lane.refined = [](const FunctionCall& c, Units) {
    return "Move to the " + Direction(c) + " lane.";
  };
  lane.check_road = LaneOnThatSide;
  lane.apply = [](const FunctionCall& c, Telemetry* t) {
    t->lane += Direction(c) == "left" ? 1 : -1;
    return nlohmann::json{{"lane", t->lane}};
  };
  rows.push_back(std::move(lane));

  return rows;
}

nlohmann::json ParametersJson(const AdasFunctionSpec& f) {
  nlohmann::json props = nlohmann::json::object();
  nlohmann::json required = nlohmann::json::array();
  for (const AdasArgument& a : f.arguments) {
    nlohmann::json p{{"type", a.type}, {"description", a.description}};
    if (a.minimum) p["minimum"] = Number(*a.minimum);
    if (a.maximum) p["maximum"] = Number(*a.maximum);
    if (!a.choices.empty()) {
      p["enum"] = nlohmann::json::array();
      for (const auto& [value, words] : a.choices) p["enum"].push_back(value);
    }
    props[a.name] = std::move(p);
    required.push_back(a.name);
  }
  return {{"type", "object"},
          {"properties", props},
          {"required", required},
          {"additionalProperties", false}};
}

}  // namespace

const std::vector<AdasFunctionSpec>& AdasFunctions() {
  static const std::vector<AdasFunctionSpec> kTable = MakeTable();
  return kTable;
}

const AdasFunctionSpec* FindAdasFunction(std::string_view name) {
  for (const AdasFunctionSpec& f : AdasFunctions()) {
    if (f.name == name) return &f;
  }
  return nullptr;
}

const nlohmann::json& AdasToolSchemas() {
  static const nlohmann::json kTools = [] {
    nlohmann::json tools = nlohmann::json::array();
    for (const AdasFunctionSpec& f : AdasFunctions()) {
      tools.push_back({{"type", "function"},
                       {"function",
                        {{"name", f.name},
                         {"description", f.description},
                         {"parameters", ParametersJson(f)}}}});
    }
    return tools;
  }();
  return kTools;
}

std::string DescribeCall(const FunctionCall& call, Units units) {
  const AdasFunctionSpec* f = FindAdasFunction(call.name);
  return f != nullptr && f->describe ? f->describe(call, units) : "run " + call.name;
}

std::string DoneSentence(const FunctionCall& call, Units units) {
  const AdasFunctionSpec* f = FindAdasFunction(call.name);
  return f != nullptr && f->done ? f->done(call, units) : "Done.";
}

std::string PageQuestion(const FunctionCall& call, Units units) {
  const AdasFunctionSpec* f = FindAdasFunction(call.name);
  if (f != nullptr && f->page_question) return f->page_question(call, units);
  return call.name + " " + call.arguments.dump() + "?";
}

Result<FunctionCall> CallFromSlots(const Slots& slots) {
  const AdasFunctionSpec* f = slots.function ? FindAdasFunction(*slots.function) : nullptr;
  if (f == nullptr || f->intent != Intent::kCallFunction) {
    return Status::InvalidArgument("no function of the table was asked for");
  }
  FunctionCall call{f->name, nlohmann::json::object()};
  for (const AdasArgument& a : f->arguments) {
    auto it = slots.choices.find(a.name);
    if (it == slots.choices.end()) {
      return Status::InvalidArgument(f->name + " needs its '" + a.name + "'");
    }
    call.arguments[a.name] = it->second;
  }
  return call;
}

}  // namespace scadas
