// The scripted demo drive (see demo.hpp).
#include "scadas/demo/demo.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <map>
#include <ostream>
#include <thread>

#include "scadas/agent/agent.hpp"
#include "scadas/backends/local/local_modules.hpp"
#include "scadas/core/speed_policy.hpp"
#include "scadas/sim/sumo_vehicle.hpp"

namespace scadas {

namespace {

// A place on the loop where the driver talks, and what they say there.
struct Place {
  std::string edge;
  double pos_m;
  // Per lap (index lap-1, the last entry repeats): the driver's lines after
  // the recommendation request. "$confirm" answers a pending proposal.
  std::vector<std::vector<std::string>> after;
};

std::vector<Place> PlacesFor(const std::string& scenario) {
  if (scenario == "highway") {
    return {
        {"hw_south",
         300,
         {{"$confirm", "what is my set speed"},
          {"$confirm", "set the following distance to 3", "$confirm"},
          {"$confirm", "what is my current speed"}}},
        {"hw_north",
         300,
         {{"make it 20 instead", "what do you see ahead"}, {"$confirm", "what do you see ahead"}}},
    };
  }
  return {
      {"south_st_1",
       60,
       {{"$confirm", "what is my set speed"},
        {"$confirm", "turn off lane keeping", "$confirm"},
        {"$confirm", "turn on lane keeping", "$confirm"}}},
      {"main_st_1",
       40,
       {{"make it 25 instead", "what do you see ahead"}, {"$confirm", "what is my current speed"}}},
  };
}

const char* kAsk = "could you recommend a safe speed for this road";

// The speed a recommendation turn recommends: its proposal, else (no
// proposal: "your set speed of 40 MPH already fits") the set speed it found.
std::optional<double> RecommendedMph(const TurnTrace& t) {
  if (std::optional<double> proposed = t.proposal ? SpeedArgument(*t.proposal) : std::nullopt) {
    return proposed;
  }
  if (t.metadata.intent == Intent::kRecommendSpeed && t.telemetry.valid &&
      t.telemetry.set_speed_mph) {
    return std::round(*t.telemetry.set_speed_mph);
  }
  return std::nullopt;
}

class Driver {
 public:
  Driver(const DemoOptions& o, SumoVehicle* v, Agent* a, std::ostream& dialogue,
         std::ostream& progress, DemoSummary* s)
      : o_(o), vehicle_(v), agent_(a), out_(dialogue), progress_(progress), s_(s) {}

  TurnTrace Say(const std::string& utterance) {
    TurnInput in;
    in.utterance = utterance;
    if (o_.vision == nullptr) in.scene = vehicle_->LatestSceneTruth();  // else the camera frame
    TurnTrace t = agent_->RunTurn(in);
    ++s_->turns;
    if (t.scene_read) ++s_->scene_sources[t.scene_source == "replay" ? "truth" : t.scene_source];
    out_ << "you>    " << utterance << "\n"
         << "scadas> " << t.response << "\n";
    if (t.scene_read && t.scene_source == "memory")
      out_ << "        [scene from memory: this view was seen here before, vision skipped]\n";
    if (t.proposal)
      out_ << "        [pending: " << t.proposal->name << " " << t.proposal->arguments.dump()
           << "]\n";
    if (t.command) {
      out_ << "        [command: " << t.command->call.name << " "
           << t.command->call.arguments.dump() << " "
           << (t.command->ok ? "ok" : "failed: " + t.command->error) << "]\n";
    }
    out_.flush();
    if (t.command) Record(*t.command);
    return t;
  }

  // Waits for the ego to reach `p` (simulated time passes at the bridge's pace).
  bool Stopped() const { return o_.stop != nullptr && o_.stop->load(); }

  Status WaitForPlace(const Place& p, double deadline) {
    bool left = false;  // it must arrive, not already be past the spot
    Result<Telemetry> t = vehicle_->WaitFor(
        [&](const Telemetry& x) {
          if (Stopped()) return true;
          if (x.edge != p.edge || x.pos_m < p.pos_m) left = true;
          return left && x.edge == p.edge && x.pos_m >= p.pos_m;
        },
        std::max(0.1, deadline - o_.clock->MonoSeconds()));
    if (t.ok()) return Status::Ok();
    if (t.status().code() == Status::Code::kOutOfRange) {
      return Status::Unavailable("the demo ran out of time (" +
                                 std::to_string(static_cast<int>(o_.timeout_s)) +
                                 " s) waiting for " + p.edge);
    }
    return t.status();
  }

  Status error;

 private:
  // After an acknowledged set_speed: wait for the ego to hold it in SUMO
  // (the car keeps driving), at most SettleBoundS, so the next place comes
  // after the speed, not before.
  void Record(const CommandResult& c) {
    DemoCommand d{c.call, c.ok, c.error, std::nullopt, false, std::nullopt, std::nullopt, 0, 0};
    if (const std::optional<double> set = c.ok ? SpeedArgument(c.call) : std::nullopt) {
      const double target = *set;
      Result<Telemetry> start = vehicle_->ReadTelemetry();
      if (start.ok()) {
        const double t0 = start->time_s;
        const double bound = SettleBoundS(start->speed_mph, target) + o_.extra_settle_s;
        std::vector<SpeedSample> samples{
            {start->time_s, start->speed_mph, std::nullopt, std::nullopt}};
        double since = -1;
        Result<Telemetry> end = vehicle_->WaitFor(
            [&](const Telemetry& t) {
              SpeedSample x{t.time_s, t.speed_mph, std::nullopt, std::nullopt};
              nlohmann::json j = vehicle_->LatestTelemetryJson();
              if (j["leader"].is_object()) {
                x.leader_gap_m = j["leader"].value("gap_m", 1e9);
                x.leader_speed_mph = j["leader"].value("speed_mph", 1e9);
              }
              samples.push_back(x);
              if (std::abs(t.speed_mph - target) >= 1) {
                since = -1;
              } else if (since < 0) {
                since = t.time_s;
              }
              // Held for 2 s: reached, not passed through on an overshoot.
              return (since >= 0 && t.time_s - since >= 2) || t.time_s - t0 >= bound;
            },
            bound / std::max(1.0, o_.pace) * 4 + 5);
        if (end.ok()) {
          SettleOutcome out = ClassifySettling(samples, target);
          if (out.settled || out.leader_limited) d.reached_mph = out.reached_mph;
          d.leader_limited = out.leader_limited;
          d.settle = out.state;
          d.speed_mph = out.speed_mph;
          d.settle_s = std::round((samples.back().time_s - t0) * 10) / 10;
          d.settle_bound_s = std::round(bound * 10) / 10;
          ++s_->set_speeds;
          if (out.state == SettleState::kReached) ++s_->set_speeds_reached;
        } else {
          error = end.status();
        }
        progress_ << "  set_speed " << target << " mph: " << SettleWords(d) << "\n";
      }
    }
    s_->commands.push_back(d);
  }

  const DemoOptions& o_;
  SumoVehicle* vehicle_;
  Agent* agent_;
  std::ostream& out_;
  std::ostream& progress_;
  DemoSummary* s_;
};

}  // namespace

const char* ToString(SettleState s) {
  switch (s) {
    case SettleState::kReached:
      return "reached";
    case SettleState::kAccelerating:
      return "still_accelerating";
    case SettleState::kBraking:
      return "still_braking";
    case SettleState::kLeaderLimited:
      return "leader_limited";
    case SettleState::kHeldBelow:
      return "held_below";
  }
  return "?";
}

std::string SettleWords(const DemoCommand& d) {
  auto mph = [](double v) {
    char b[32];
    std::snprintf(b, sizeof b, "%.1f mph", v);
    return std::string(b);
  };
  if (!d.settle) return "not watched";
  const std::string after = " after " + std::to_string(static_cast<int>(d.settle_s)) + " s";
  switch (*d.settle) {
    case SettleState::kReached:
      return "reached " + mph(*d.reached_mph) + " in " +
             std::to_string(static_cast<int>(d.settle_s)) + " s";
    case SettleState::kLeaderLimited:
      return "held back by a slower leader at " + mph(*d.speed_mph) + after;
    case SettleState::kAccelerating:
      return "still accelerating, at " + mph(*d.speed_mph) + after + " (the wait's bound)";
    case SettleState::kBraking:
      return "still braking, at " + mph(*d.speed_mph) + after + " (the wait's bound)";
    case SettleState::kHeldBelow:
      return "held below it, at " + mph(*d.speed_mph) + " and no longer gaining" + after +
             " (the wait's bound; traffic beyond the 150 m the car reports?)";
  }
  return "?";
}

double SettleBoundS(double from_mph, double to_mph) {
  constexpr double kGentleAccelMps2 = 1.0, kApproachS = 10;
  const double mps_per_mph = kKmhPerMph / 3.6;
  return std::abs(to_mph - from_mph) * mps_per_mph / kGentleAccelMps2 + kApproachS;
}

SettleOutcome ClassifySettling(const std::vector<SpeedSample>& samples, double target_mph) {
  SettleOutcome o;
  if (samples.empty()) return o;
  const SpeedSample& last = samples.back();
  const double start = samples.front().speed_mph;
  o.speed_mph = std::round(last.speed_mph * 10) / 10;
  o.settled = std::abs(last.speed_mph - target_mph) < 1;
  double best = start;
  for (const SpeedSample& x : samples) best = std::max(best, x.speed_mph);
  // Not settled on the way up (a red light, a leader): the best it managed.
  double reached = o.settled ? last.speed_mph : (target_mph > start ? best : last.speed_mph);
  o.reached_mph = std::round(reached * 10) / 10;
  const bool slow_leader = last.leader_gap_m && *last.leader_gap_m < 80 && last.leader_speed_mph &&
                           *last.leader_speed_mph < target_mph - 1;
  o.leader_limited = !o.settled && slow_leader && o.reached_mph < target_mph - 1;
  // Below the set speed: still gaining over the last 5 s, or held there.
  // (The lowest since the last sample 5 s or more before the end.)
  double low5 = last.speed_mph;
  for (const SpeedSample& x : samples) {
    if (x.time_s <= last.time_s - 5) low5 = x.speed_mph;
    low5 = std::min(low5, x.speed_mph);
  }
  const bool gaining = last.speed_mph - low5 >= 0.5 || last.time_s - samples.front().time_s < 5;
  o.state = o.settled                      ? SettleState::kReached
            : o.leader_limited             ? SettleState::kLeaderLimited
            : last.speed_mph >= target_mph ? SettleState::kBraking
            : gaining                      ? SettleState::kAccelerating
                                           : SettleState::kHeldBelow;
  return o;
}

void to_json(nlohmann::json& j, const DemoSummary& s) {
  nlohmann::json commands = nlohmann::json::array();
  for (const DemoCommand& c : s.commands) {
    nlohmann::json x{{"name", c.call.name}, {"arguments", c.call.arguments}, {"ok", c.ok}};
    x["reached_mph"] = c.reached_mph ? nlohmann::json(*c.reached_mph) : nlohmann::json();
    x["leader_limited"] = c.leader_limited;
    if (c.settle) {
      x["settle"] = ToString(*c.settle);
      x["speed_mph"] = c.speed_mph ? nlohmann::json(*c.speed_mph) : nlohmann::json();
      x["settle_s"] = c.settle_s;
      x["settle_bound_s"] = c.settle_bound_s;
    }
    if (!c.ok) x["error"] = c.error;
    commands.push_back(x);
  }
  nlohmann::json revisits = nlohmann::json::array();
  for (const DemoRevisit& r : s.revisits) {
    revisits.push_back({{"place", r.place},
                        {"weather", r.weather},
                        {"recommended_mph", r.recommended_mph},
                        {"truth_mph", r.truth_mph},
                        {"over_truth_mph", r.over_truth_mph}});
  }
  j = {{"scenario", s.scenario},
       {"laps", s.laps},
       {"turns", s.turns},
       {"commands", commands},
       {"revisits", revisits},
       {"max_revisit_spread_mph", s.max_revisit_spread_mph},
       {"max_over_truth_mph", s.max_over_truth_mph},
       {"recommendations", s.recommendations},
       {"set_speeds", s.set_speeds},
       {"set_speeds_reached", s.set_speeds_reached},
       {"wall_s", s.wall_s},
       {"bridge", s.bridge},
       {"scene_sources", s.scene_sources}};
  if (!s.error.empty()) j["error"] = s.error;
  j["stopped"] = s.stopped;
}

Result<DemoSummary> RunDemo(const DemoOptions& o, std::ostream& dialogue, std::ostream& progress) {
  if (o.scenario != "highway" && o.scenario != "downtown") {
    return Status::InvalidArgument("unknown scenario '" + o.scenario +
                                   "' (expected highway or downtown)");
  }
  if (o.laps < 1 || o.laps > 50) return Status::InvalidArgument("laps must be 1..50");
  const double start = o.clock->MonoSeconds();
  Result<int> pub_port = FreeLocalPort();
  Result<int> rep_port = FreeLocalPort();
  if (!pub_port.ok()) return pub_port.status();
  if (!rep_port.ok()) return rep_port.status();
  BridgeOptions b;
  b.scenario = o.scenario;
  b.weather = o.weather;
  b.driver_seed = o.driver_seed;
  b.pace = o.pace;
  b.frame_hz = 0.5;
  b.sumo_binary = o.sumo_binary;
  b.clock = o.clock;
  b.pub_endpoint = "tcp://127.0.0.1:" + std::to_string(*pub_port);
  b.rep_endpoint = "tcp://127.0.0.1:" + std::to_string(*rep_port);
  Result<std::unique_ptr<SimBridge>> bridge = SimBridge::Start(b);
  if (!bridge.ok()) return bridge.status();
  Status bridge_result;
  std::thread loop([&] { bridge_result = (*bridge)->Run(); });

  SumoVehicleOptions vo;
  vo.telemetry_endpoint = b.pub_endpoint;
  vo.command_endpoint = b.rep_endpoint;
  vo.clock = o.clock;
  Result<std::unique_ptr<SumoVehicle>> vehicle = SumoVehicle::Connect(vo);
  DemoSummary s;
  s.scenario = o.scenario;
  if (!vehicle.ok()) {
    (*bridge)->RequestStop();
    loop.join();
    return vehicle.status();
  }
  AgentOptions ao;
  ao.units = o.units;
  ao.memory = o.memory;
  ao.reuse_remembered_views = o.reuse_remembered_views;
  ao.clock = o.clock;
  Agent agent(MakeLocalModules(), vehicle->get(), o.vision, ao);
  Driver driver(o, vehicle->get(), &agent, dialogue, progress, &s);
  const std::vector<Place> places = PlacesFor(o.scenario);
  std::map<std::string, size_t> revisit_index;
  const double deadline = start + o.timeout_s;

  progress << "demo: " << o.scenario << ", " << o.laps << " laps, SUMO at " << o.pace
           << "x real time; waiting for the ego to enter the network\n";
  Status failed;
  for (int lap = 1; lap <= o.laps && failed.ok(); ++lap) {
    for (const Place& p : places) {
      if (Status w = driver.WaitForPlace(p, deadline); !w.ok()) {
        failed = w;
        break;
      }
      if (driver.Stopped()) break;
      nlohmann::json tj = (*vehicle)->LatestTelemetryJson();
      progress << "[lap " << lap << "/" << o.laps << "] " << p.edge << " @"
               << static_cast<int>(p.pos_m) << " m, "
               << static_cast<int>(std::round(tj.value("speed_mph", 0.0))) << " mph, "
               << tj.value("weather", std::string("?")) << ", sim "
               << static_cast<int>(tj.value("sim_time_s", 0.0)) << " s, wall "
               << static_cast<int>(o.clock->MonoSeconds() - start) << " s\n";
      progress.flush();
      // The truth the recommendation is held against: the renderer's facts
      // of the newest frame when the driver asks.
      std::optional<SceneFacts> truth = (*vehicle)->LatestSceneTruth();
      TurnTrace ask = driver.Say(kAsk);
      std::optional<double> rec = RecommendedMph(ask);
      std::string weather = ask.scene ? std::string(ToString(ask.scene->weather)) : "unknown";
      std::string key = p.edge + "@" + std::to_string(static_cast<int>(p.pos_m)) + "|" + weather;
      if (!revisit_index.count(key)) {
        revisit_index[key] = s.revisits.size();
        s.revisits.push_back(
            {p.edge + "@" + std::to_string(static_cast<int>(p.pos_m)), weather, {}, {}, {}});
      }
      if (rec) {
        DemoRevisit& r = s.revisits[revisit_index[key]];
        r.recommended_mph.push_back(*rec);
        if (truth && ask.telemetry.valid) {
          const double allowed = RecommendSpeed(*truth, ask.telemetry).speed_mph;
          const double over = std::max(0.0, *rec - allowed);
          r.truth_mph.push_back(allowed);
          r.over_truth_mph.push_back(over);
          s.max_over_truth_mph = std::max(s.max_over_truth_mph, over);
          ++s.recommendations;
        }
      }
      const auto& lines = p.after[std::min(static_cast<size_t>(lap - 1), p.after.size() - 1)];
      for (const std::string& line : lines) {
        if (line == "$confirm") {
          if (agent.pending()) driver.Say(lap % 2 ? "yes please" : "yes go ahead");
        } else {
          driver.Say(line);
        }
        if (!driver.error.ok()) break;
      }
      if (!driver.error.ok()) {
        failed = driver.error;
        break;
      }
    }
    if (driver.Stopped()) {
      s.stopped = true;
      break;
    }
    if (failed.ok()) s.laps = lap;
  }
  if (!failed.ok()) {
    // Let the driver hear it from the agent, then stop.
    driver.Say("what is my current speed");
    driver.Say("set the speed to 50");
    s.error = failed.message();
  }
  (*bridge)->RequestStop();
  loop.join();
  // The bridge's own failure is the root cause ("SUMO is not reachable ...");
  // the agent side may only have seen its symptom (telemetry went silent).
  if (!bridge_result.ok()) {
    const std::string& why = bridge_result.message();
    s.error = why.rfind("SUMO is not reachable", 0) == 0 ? why : "SUMO is not reachable: " + why;
  }
  for (const DemoRevisit& r : s.revisits) {
    if (r.recommended_mph.size() < 2) continue;  // the first visit precedes the decision
    auto [lo, hi] = std::minmax_element(r.recommended_mph.begin() + 1, r.recommended_mph.end());
    s.max_revisit_spread_mph = std::max(s.max_revisit_spread_mph, *hi - *lo);
  }
  s.bridge = (*bridge)->stats();
  s.wall_s = o.clock->MonoSeconds() - start;
  return s;
}

}  // namespace scadas
