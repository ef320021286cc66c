// The local backend's responder: short spoken replies from templates,
// grounded in telemetry, scene facts, memory and the speed policy.
#include <cctype>
#include <cmath>

#include "scadas/responder.hpp"

namespace scadas {
namespace {

constexpr const char* kApplyQuestion = "Would you like to apply this setting?";

std::string Capitalize(std::string s) {
  if (!s.empty()) s[0] = static_cast<char>(std::toupper(static_cast<unsigned char>(s[0])));
  return s;
}

// "set the speed to 40 MPH", "set the following distance to 3", ...
std::string DescribeCall(const FunctionCall& c, Units u) {
  if (c.name == "set_speed") return "set the speed to " + FormatSpeed(c.arguments["speed"].get<double>(), u);
  if (c.name == "set_following_distance") {
    return "set the following distance to " + std::to_string(c.arguments["gap"].get<int>()) + " of 4";
  }
  if (c.name == "set_lane_keeping") {
    return std::string("turn lane keeping ") + (c.arguments["enabled"].get<bool>() ? "on" : "off");
  }
  return "run " + c.name;
}

// "Speed has been set to 40 MPH." and its siblings, said only after the ack.
std::string Done(const FunctionCall& c, Units u) {
  if (c.name == "set_speed") {
    return "Speed has been set to " + FormatSpeed(c.arguments["speed"].get<double>(), u) + ".";
  }
  if (c.name == "set_following_distance") {
    return "Following distance has been set to " + std::to_string(c.arguments["gap"].get<int>()) +
           " of 4.";
  }
  if (c.name == "set_lane_keeping") {
    return std::string("Lane keeping is now ") + (c.arguments["enabled"].get<bool>() ? "on." : "off.");
  }
  return "Done.";
}

std::string Visibility(double m) {
  double step = m < 100 ? 10 : m < 1000 ? 50 : 100;
  return "about " + std::to_string(std::lround(std::round(m / step) * step)) + " m";
}

class LocalResponder final : public Responder {
 public:
  explicit LocalResponder(SpeedPolicyParams p) : params_(p) {}

  Result<Response> Respond(const RefinedQuery& q, const TurnContext& c) override {
    const Metadata& m = q.metadata;
    switch (m.intent) {
      case Intent::kRecommendSpeed: return Recommend(c);
      case Intent::kSetSpeed:
      case Intent::kAdjustSpeed:
      case Intent::kSetFollowingDistance:
      case Intent::kSetLaneKeeping: return DirectRequest(c);
      case Intent::kConfirm:
      case Intent::kModify: return Decision(m.intent, c);
      case Intent::kReject: return Reject(c);
      case Intent::kQueryStatus: return Text(Status(m.slots.topic.value_or("all"), c));
      case Intent::kQueryScene: return Text(Scene(m.slots.topic.value_or("scene"), c));
      case Intent::kAuditHistory: return Text(Audit(m, c));
      case Intent::kExplain: return Explain(c);
      case Intent::kUnknown:
        return Text(m.clarification.value_or("Sorry, could you say that another way?"));
    }
    return Text("Sorry, could you say that another way?");
  }

 private:
  static Response Text(std::string s) {
    Response r;
    r.text = std::move(s);
    return r;
  }

  Response Recommend(const TurnContext& c) {
    Response r;
    SpeedRecommendation rec = RecommendSpeed(c.scene, c.telemetry, params_);
    std::string reason = SpeedReason(rec, c.scene, c.units);
    int speed = rec.speed_mph;
    std::string lead;
    if (c.revisit && c.revisit->confirmed_speed_mph) {
      // The revisit rule: the driver's own confirmed answer at this place and
      // in these conditions, kept unless it breaks the guard's hard bound.
      int mine = static_cast<int>(std::lround(*c.revisit->confirmed_speed_mph));
      if (mine <= MaxAllowedSpeedMph(c.telemetry)) {
        speed = mine;
        rec.speed_mph = mine;
        rec.limiter = SpeedLimiter::kDriverPreference;
        std::string weather(ToString(c.scene.weather));
        lead = "Last time here" + (c.scene.weather != Weather::kUnknown ? " in " + weather : "") +
               " you chose " + FormatSpeed(mine, c.units) + ". ";
        reason = "that is your own choice for this place in these conditions";
      }
    }
    r.recommendation = rec;
    r.reason = reason;
    double current = c.telemetry.set_speed_mph.value_or(-1);
    if (std::lround(current) == speed) {
      r.text = lead + "Your set speed of " + FormatSpeed(speed, c.units) + " already fits: " +
               reason + ".";
      return r;
    }
    r.proposal = FunctionCall{"set_speed", {{"speed", speed}}};
    r.text = lead + "I recommend " + FormatSpeed(speed, c.units) + ": " + reason + ". " +
             kApplyQuestion;
    return r;
  }

  static Response DirectRequest(const TurnContext& c) {
    Response r;
    if (c.actuation.refusal) {
      r.text = "I can't do that: " + *c.actuation.refusal + ".";
      return r;
    }
    if (!c.actuation.proposed) return Text("Sorry, I couldn't work out the change you want.");
    r.proposal = c.actuation.proposed;
    r.reason = "you asked for it";
    r.text = "I'll " + DescribeCall(*c.actuation.proposed, c.units) + ". Shall I go ahead?";
    return r;
  }

  static Response Decision(Intent intent, const TurnContext& c) {
    const ActuationOutcome& a = c.actuation;
    if (a.command && a.command->ok) {
      std::string lead = intent == Intent::kModify ? "OK, changed. " : "";
      return Text(lead + Done(a.command->call, c.units));
    }
    if (a.command) return Text("I couldn't apply it: " + a.command->error + ". Nothing was changed.");
    std::string why = a.refusal.value_or("there is nothing waiting for confirmation");
    if (why.find("expired") != std::string::npos || why.find("conditions changed") != std::string::npos) {
      return Text(Capitalize(why) + ", so I didn't apply it. Ask me again and I'll check the road.");
    }
    return Text(Capitalize(why) + ", so nothing was changed.");
  }

  static Response Reject(const TurnContext& c) {
    if (!c.pending) return Text("OK. There was nothing pending, so nothing changes.");
    std::string keep;
    if (c.pending->call.name == "set_speed" && c.telemetry.set_speed_mph) {
      keep = " at " + FormatSpeed(*c.telemetry.set_speed_mph, c.units);
    }
    return Text("OK, I'll leave it" + keep + ".");
  }

  static std::string Status(const std::string& topic, const TurnContext& c) {
    const Telemetry& t = c.telemetry;
    if (!t.valid) return "I can't read the car's state right now.";
    std::string set = t.set_speed_mph ? "Your set speed is " + FormatSpeed(*t.set_speed_mph, c.units) + "."
                                      : "Adaptive cruise has no set speed.";
    std::string speed = "You're going " + FormatSpeed(t.speed_mph, c.units) + ".";
    std::string limit = t.speed_limit_mph
                            ? "The speed limit here is " + FormatSpeed(*t.speed_limit_mph, c.units) + "."
                            : "I don't know the speed limit here.";
    std::string gap = "Following distance is set to " + std::to_string(t.gap) + " of 4.";
    std::string lane = std::string("Lane keeping is ") + (t.lane_keeping ? "on." : "off.");
    if (topic == "set_speed") return set;
    if (topic == "speed") return speed + " " + limit;
    if (topic == "limit") return limit;
    if (topic == "gap") return gap;
    if (topic == "lane_keeping") return lane;
    return speed + " " + set + " " + gap + " " + lane;
  }

  static std::string Scene(const std::string& topic, const TurnContext& c) {
    const SceneFacts& s = c.scene;
    if (s.Empty()) return "I can't see the road right now: there is no camera frame or scene to look at.";
    if (topic == "weather") {
      switch (s.weather) {
        case Weather::kClear: return "It's clear" + std::string(s.light == Light::kNight ? ", at night." : ".");
        case Weather::kRain: return "It's raining and the road is wet.";
        case Weather::kFog:
          return "It's foggy" + (s.visibility_m ? ", with visibility " + Visibility(*s.visibility_m) : std::string()) + ".";
        default: return "I can't tell the weather from here.";
      }
    }
    if (topic == "visibility") {
      return s.visibility_m ? "Visibility is " + Visibility(*s.visibility_m) + "."
                            : "I can't estimate the visibility right now.";
    }
    if (topic == "traffic") {
      if (s.traffic == Traffic::kUnknown) return "I can't tell how busy the road is.";
      std::string ahead = s.vehicles_ahead ? ", " + std::to_string(*s.vehicles_ahead) + " vehicles ahead" : "";
      return "Traffic is " + std::string(ToString(s.traffic)) + ahead + ".";
    }
    if (topic == "pedestrians") {
      if (!s.pedestrians) return "I can't tell whether there are pedestrians.";
      return *s.pedestrians == 0 ? "I don't see any pedestrians."
                                 : "I see " + std::to_string(*s.pedestrians) + " pedestrians.";
    }
    std::string d = c.scene_description.empty() ? Describe(s) : c.scene_description;
    return "Here is what I see: " + d + ".";
  }

  static std::string Audit(const Metadata& m, const TurnContext& c) {
    for (const MemoryHit& h : c.memory) {
      if (!h.confirmed_speed_mph) continue;
      if (m.slots.weather && h.facts.weather != *m.slots.weather) continue;
      std::string where = h.same_place ? "here" : "in a similar scene";
      std::string w = h.facts.weather != Weather::kUnknown ? " in " + std::string(ToString(h.facts.weather)) : "";
      return "Last time " + where + w + " you chose " + FormatSpeed(*h.confirmed_speed_mph, c.units) + ".";
    }
    return "I don't have a decision of yours stored for that yet.";
  }

  static Response Explain(const TurnContext& c) {
    if (!c.last_proposal) return Text("I haven't made a recommendation yet.");
    return Text("I suggested to " + DescribeCall(c.last_proposal->call, c.units) + " because " +
                c.last_proposal->reason + ".");
  }

  SpeedPolicyParams params_;
};

}  // namespace

std::unique_ptr<Responder> MakeLocalResponder(SpeedPolicyParams params) {
  return std::make_unique<LocalResponder>(params);
}

}  // namespace scadas
