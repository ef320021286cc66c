// The local backend's responder: short spoken replies from templates,
// grounded in telemetry, scene facts, memory and the speed policy.
#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdio>
#include <map>
#include <tuple>
#include <vector>

#include "scadas/backends/local/local_modules.hpp"
#include "scadas/core/adas_functions.hpp"
#include "scadas/core/responder.hpp"
#include "scadas/core/road_conditions.hpp"

namespace scadas {
namespace {

std::string Capitalize(std::string s) {
  if (!s.empty()) s[0] = static_cast<char>(std::toupper(static_cast<unsigned char>(s[0])));
  return s;
}

// " in rain", " in fog", " in clear weather" (and " at night"), or "".
std::string InWeather(const SceneFacts& f) {
  std::string w;
  if (const WeatherRow* r = FindWeather(f.weather)) w = " " + std::string(r->in_weather);
  if (f.light == Light::kNight) w += " at night";
  return w;
}

// What differs between the conditions then and now, e.g. "it is foggy with
// visibility about 60 m"; "" when nothing the policy uses changed.
std::string WhatChanged(const SceneFacts& then, const SceneFacts& now) {
  std::vector<std::string> parts;
  if (then.weather != now.weather) {
    const WeatherRow* w = FindWeather(now.weather);
    parts.push_back(w ? "it is " + std::string(w->it_is) : "I can't tell the weather");
  }
  if (then.light != now.light && now.light != Light::kUnknown) {
    parts.push_back(now.light == Light::kNight ? "it is dark" : "it is daylight");
  }
  if (now.visibility_m &&
      (!then.visibility_m || std::abs(*now.visibility_m - *then.visibility_m) >
                                 0.3 * std::max(*now.visibility_m, *then.visibility_m))) {
    parts.push_back(
        "visibility is " + VisibilityWords(*now.visibility_m) +
        (then.visibility_m ? " instead of " + VisibilityWords(*then.visibility_m) : std::string()));
  }
  if (then.road_type != now.road_type && now.road_type != RoadType::kUnknown) {
    parts.push_back("the road reads as " + std::string(ToString(now.road_type)));
  }
  std::string out;
  for (size_t i = 0; i < parts.size(); ++i) {
    if (i > 0) out += i + 1 == parts.size() ? " and " : ", ";
    out += parts[i];
  }
  return out;
}

class LocalResponder final : public Responder {
 public:
  explicit LocalResponder(SpeedPolicyParams p) : params_(p) {}

  Result<Response> Respond(const RefinedQuery& q, const TurnContext& c) override {
    const Metadata& m = q.metadata;
    switch (m.intent) {
      case Intent::kRecommendSpeed:
        return Recommend(c);
      case Intent::kSetSpeed:
      case Intent::kAdjustSpeed:
      case Intent::kSetFollowingDistance:
      case Intent::kSetLaneKeeping:
      case Intent::kCallFunction:
        return DirectRequest(c);
      case Intent::kConfirm:
      case Intent::kModify:
        return Decision(m.intent, c);
      case Intent::kReject:
        return Reject(c);
      case Intent::kQueryStatus:
        return Text(Status(m.slots.topic.value_or("all"), c));
      case Intent::kQueryScene:
        return Text(Scene(m.slots.topic.value_or("scene"), c));
      case Intent::kAuditHistory:
        return Text(Audit(m, c));
      case Intent::kExplain:
        return Explain(c);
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
    // Proposed in the unit it is said in: 5 km/h steps for a metric driver.
    SpeedPolicyParams policy = params_;
    policy.units = c.units;
    SpeedRecommendation rec = RecommendSpeed(c.scene, c.telemetry, policy);
    std::string reason = SpeedReason(rec, c.scene, c.units);
    double speed = rec.speed_mph;
    std::string lead;
    if (c.revisit && c.revisit->confirmed_speed_mph) {
      // The revisit rule: the driver's own confirmed answer at this place and
      // in these conditions (whole in the driver's unit: a choice made in the
      // other one reads whole), up to what was recommended there then, and
      // inside the guard's hard bound.
      double mine = RoundToWhole(*c.revisit->confirmed_speed_mph, c.units);
      double offer = RevisitOfferMph(*c.revisit->confirmed_speed_mph,
                                     c.revisit->recommended_speed_mph, speed, c.units);
      if (offer <= MaxAllowedSpeedMph(c.telemetry) + 1e-9) {
        speed = offer;
        rec.speed_mph = offer;
        rec.limiter = SpeedLimiter::kDriverPreference;
        lead = "Last time here" + InWeather(c.scene) + " you chose " + FormatSpeed(mine, c.units);
        if (offer < mine) {
          lead += ", more than I suggest in these conditions. ";
          reason = "it is what I recommended here in these conditions before";
        } else {
          lead += ". ";
          reason = "that is your own choice for this place in these conditions";
        }
      }
    }
    bool kept_mine = rec.limiter == SpeedLimiter::kDriverPreference;
    if (!kept_mine && c.revisit && c.revisit->decision == "rejected" &&
        c.revisit->recommended_speed_mph &&
        SameSpeed(*c.revisit->recommended_speed_mph, speed, c.units)) {
      // A rejected recommendation is not offered again unchanged.
      r.recommendation = rec;
      r.reason = reason;
      r.text = "Last time here" + InWeather(c.scene) + " you turned down " +
               FormatSpeed(speed, c.units) +
               ", so I won't offer it again. It is still what I'd suggest: " + reason +
               ". Tell me a speed if you'd like a change.";
      return r;
    }
    if (!kept_mine) {
      // A known place in other conditions: recompute, and say what changed.
      for (const MemoryHit& h : c.memory) {
        if (!h.same_place || h.same_conditions || !h.confirmed_speed_mph) continue;
        std::string changed = WhatChanged(h.facts, c.scene);
        if (changed.empty()) continue;
        lead = "Last time here" + InWeather(h.facts) + " you chose " +
               FormatSpeed(*h.confirmed_speed_mph, c.units) + "; now " + changed +
               ", so I worked it out again. ";
        break;
      }
    }
    r.recommendation = rec;
    r.reason = reason;
    const std::optional<double>& current = c.telemetry.set_speed_mph;
    if (current && SameSpeed(*current, speed, c.units)) {
      r.text = lead + "Your set speed of " + FormatSpeed(speed, c.units) +
               " already fits: " + reason + ".";
      return r;
    }
    r.proposal = SetSpeedCall(speed);
    r.text = lead + "I recommend " + FormatSpeed(speed, c.units) + ": " + reason + ". " +
             std::string(kApplyQuestion);
    return r;
  }

  // Words the recogniser was unsure of, repeated to the driver (nothing acted on).
  static Response AskedBack(const std::string& heard, const std::string& what_next) {
    return Text("Did you say \"" + heard + "\"? " + what_next);
  }

  static Response DirectRequest(const TurnContext& c) {
    Response r;
    if (c.actuation.asked_back) {
      return AskedBack(*c.actuation.asked_back,
                       "I didn't hear it clearly; say it again and I'll propose it.");
    }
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
      return Text(lead + DoneSentence(a.command->call, c.units));
    }
    if (a.command)
      return Text("I couldn't apply it: " + a.command->error + ". Nothing was changed.");
    if (a.asked_back)
      return AskedBack(*a.asked_back, "Say it again to apply it, or no to leave it.");
    std::string why = a.refusal.value_or("there is nothing waiting for confirmation");
    if (why.find("expired") != std::string::npos ||
        why.find("conditions changed") != std::string::npos) {
      return Text(Capitalize(why) +
                  ", so I didn't apply it. Ask me again and I'll check the road.");
    }
    return Text(Capitalize(why) + ", so nothing was changed.");
  }

  static Response Reject(const TurnContext& c) {
    if (!c.pending) return Text("OK. There was nothing pending, so nothing changes.");
    std::string keep;
    if (c.pending->call.Is(AdasFunction::kSetSpeed) && c.telemetry.set_speed_mph) {
      keep = " at " + FormatSpeed(*c.telemetry.set_speed_mph, c.units);
    }
    return Text("OK, I'll leave it" + keep + ".");
  }

  static std::string Status(const std::string& topic, const TurnContext& c) {
    const Telemetry& t = c.telemetry;
    if (!t.valid) return "I can't read the car's state right now.";
    std::string set = t.set_speed_mph
                          ? "Your set speed is " + FormatSpeed(*t.set_speed_mph, c.units) + "."
                          : "Adaptive cruise has no set speed.";
    std::string speed = "You're going " + FormatSpeed(t.speed_mph, c.units) + ".";
    std::string limit = t.speed_limit_mph ? "The speed limit here is " +
                                                FormatLimit(*t.speed_limit_mph, c.units) + "."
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
    if (s.Empty())
      return "I can't see the road right now: there is no camera frame or scene to look at.";
    if (topic == "weather") {
      const WeatherRow* w = FindWeather(s.weather);
      if (!w) return "I can't tell the weather from here.";
      // A veiled view says how far it reaches; a dry road says when it is night.
      std::string out(w->scene_answer);
      if (w->veils_view && s.visibility_m)
        out += ", with visibility " + VisibilityWords(*s.visibility_m);
      if (!w->Slippery() && s.light == Light::kNight) out += ", at night";
      return out + ".";
    }
    if (topic == "visibility") {
      return s.visibility_m ? "Visibility is " + VisibilityWords(*s.visibility_m) + "."
                            : "I can't estimate the visibility right now.";
    }
    if (topic == "traffic") {
      if (s.traffic == Traffic::kUnknown) return "I can't tell how busy the road is.";
      std::string ahead =
          s.vehicles_ahead ? ", " + std::to_string(*s.vehicles_ahead) + " vehicles ahead" : "";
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
    if (!c.memory_enabled)
      return "Scene memory is off in this session, so I keep no record of your decisions.";
    std::vector<const MemoryHit*> mine;
    for (const MemoryHit& h : c.memory) {
      if (!h.confirmed_speed_mph) continue;
      if (m.slots.weather && h.facts.weather != *m.slots.weather) continue;
      mine.push_back(&h);
    }
    std::string w = m.slots.weather ? " in " + std::string(ToString(*m.slots.weather)) : "";
    if (mine.empty()) {
      return m.slots.here ? "I don't have a decision of yours stored for this place" + w + " yet."
                          : "I don't have a decision of yours stored for that yet.";
    }
    auto newest = [](const std::vector<const MemoryHit*>& v) {
      return *std::max_element(v.begin(), v.end(), [](const MemoryHit* a, const MemoryHit* b) {
        return a->scene_id < b->scene_id;
      });
    };
    if (m.slots.here) return Nearest(mine, w, c.units);
    const MemoryHit* last = newest(mine);
    if (mine.size() == 1) {
      return "Last time" + std::string(last->same_place ? " here" : "") + InWeather(last->facts) +
             " you chose " + FormatSpeed(*last->confirmed_speed_mph, c.units) + When(*last) + ".";
    }
    // "Usually": the value chosen most often (the newest wins a tie), counted
    // as the driver reads it: 70 km/h is 43.5 mph, and must not come back as 69.
    std::map<long, std::pair<int, long long>> counts;  // shown value -> (times, newest scene)
    for (const MemoryHit* h : mine) {
      auto& e = counts[std::lround(InUnits(*h->confirmed_speed_mph, c.units))];
      e.first++;
      e.second = std::max(e.second, h->scene_id);
    }
    auto best = std::max_element(counts.begin(), counts.end(),
                                 [](const auto& a, const auto& b) { return a.second < b.second; });
    return "You usually choose " +
           FormatSpeed(FromUnits(static_cast<double>(best->first), c.units), c.units) + w + " (" +
           std::to_string(best->second.first) + " of your " + std::to_string(mine.size()) +
           " decisions); last time you chose " + FormatSpeed(*last->confirmed_speed_mph, c.units) +
           When(*last) + ".";
  }

  // "Here" as a driver means it: around here on this road, and lately. The
  // decision at this very place if there is one, else the nearest on this
  // road, else the newest anywhere, each said with where and when it was.
  // (The revisit rule, which proposes a past choice, keeps to the exact place.)
  static std::string Nearest(const std::vector<const MemoryHit*>& mine, const std::string& w,
                             Units u) {
    auto rank = [](const MemoryHit* h) {
      int tier = h->same_place ? 0 : h->road_offset_m ? 1 : 2;
      double far = h->road_offset_m ? std::abs(*h->road_offset_m) : 0;
      return std::tuple(tier, tier == 1 ? far : 0.0, -h->scene_id);
    };
    const MemoryHit* best = *std::min_element(
        mine.begin(), mine.end(),
        [&](const MemoryHit* a, const MemoryHit* b) { return rank(a) < rank(b); });
    std::string value = FormatSpeed(*best->confirmed_speed_mph, u);
    if (best->same_place) {
      return "Last time here" + InWeather(best->facts) + " you chose " + value + When(*best) + ".";
    }
    if (best->road_offset_m) {
      return "You chose " + value + InWeather(best->facts) + " " + AlongRoad(*best->road_offset_m) +
             When(*best) + ".";
    }
    return "I don't have a decision of yours on this road" + w + " yet; the most recent was " +
           value + InWeather(best->facts) + " on another road" + When(*best) + ".";
  }

  // "about 150 m back on this road", "about 1.2 km ahead on this road".
  static std::string AlongRoad(double offset_m) {
    double d = std::abs(offset_m);
    std::string far;
    if (d < 1000) {
      double step = d < 100 ? 10 : 50;
      far = std::to_string(static_cast<long>(std::max(step, std::round(d / step) * step))) + " m";
    } else {
      char buf[16];
      std::snprintf(buf, sizeof buf, "%.1f km", d / 1000);
      far = buf;
    }
    return "about " + far + (offset_m < 0 ? " back" : " ahead") + " on this road";
  }

  // ", a minute ago", ", 5 minutes ago", ...; "" when the time is unknown.
  static std::string When(const MemoryHit& h) {
    if (!h.age_s) return "";
    double s = std::max(0.0, *h.age_s);
    auto count = [](long n, const char* one, const char* many) {
      return n == 1 ? std::string(one) : std::to_string(n) + " " + many;
    };
    if (s < 45) return ", just now";
    if (s < 90) return ", a minute ago";
    if (s < 45 * 60) return ", " + count(std::lround(s / 60), "a minute", "minutes") + " ago";
    if (s < 22 * 3600) return ", " + count(std::lround(s / 3600), "an hour", "hours") + " ago";
    return ", " + count(std::lround(s / 86400), "a day", "days") + " ago";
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
