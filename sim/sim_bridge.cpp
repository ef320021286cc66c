// The bridge loop: step SUMO, publish telemetry and frames, answer commands.
#include "scadas/sim/sim_bridge.hpp"

#include <sys/resource.h>
#include <unistd.h>

#include <cerrno>
#include <chrono>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <mutex>
#include <nlohmann/json.hpp>
#include <sstream>
#include <thread>
#include <zmq.hpp>

#include "scadas/core/adas_functions.hpp"
#include "scadas/core/bridge_messages.hpp"
#include "scadas/core/function_call.hpp"
#include "scadas/core/road_conditions.hpp"
#include "scadas/core/units.hpp"
#include "scadas/sim/camera_renderer.hpp"
#include "scadas/sim/simulated_driver.hpp"
#include "traci_client.hpp"
#include "traci_constants.hpp"

namespace scadas {

// The scenario's weather by edge. Named, not in the anonymous namespace below:
// SimBridge::Impl holds one, and a member's type must not have internal
// linkage when this file is compiled as part of a unity batch.
namespace bridge_weather {

struct WeatherSpec {
  Weather weather = Weather::kClear;
  std::optional<double> visibility_m;
};

struct Schedule {
  WeatherSpec fallback;
  std::map<std::string, WeatherSpec> by_edge;
  const WeatherSpec& For(const std::string& edge) const {
    auto it = by_edge.find(edge);
    return it == by_edge.end() ? fallback : it->second;
  }
};

}  // namespace bridge_weather
using bridge_weather::Schedule;
using bridge_weather::WeatherSpec;

namespace {

// Lane-change modes: with lane keeping on, the ego changes lanes only when its
// route needs it; off, SUMO's default (it also overtakes and keeps right).
constexpr int kLaneKeepingMode = 0b001000000001;     // 513: a requested change waits for a safe gap
constexpr int kFreeLaneChangeMode = 0b011001010101;  // 1621, SUMO's default
// How long a lane the driver asked for is held against SUMO's own choices.
constexpr double kHoldChangedLaneS = 30;

// CPU seconds (user + system) of another process, 0 when unreadable.
double ProcessCpuSeconds(pid_t pid) {
  std::ifstream in("/proc/" + std::to_string(pid) + "/stat");
  std::string line;
  if (pid <= 0 || !std::getline(in, line)) return 0;
  auto close = line.rfind(')');
  if (close == std::string::npos) return 0;
  std::istringstream rest(line.substr(close + 2));
  std::string field;
  double ticks = 0;
  for (int i = 3; i <= 15 && rest >> field; ++i) {
    if (i == 14 || i == 15) ticks += std::stod(field);
  }
  return ticks / static_cast<double>(sysconf(_SC_CLK_TCK));
}

double CpuSeconds() {
  rusage u{};
  getrusage(RUSAGE_SELF, &u);
  return static_cast<double>(u.ru_utime.tv_sec + u.ru_stime.tv_sec) +
         static_cast<double>(u.ru_utime.tv_usec + u.ru_stime.tv_usec) * 1e-6;
}

// Gap setting 1 (closest) .. 4 (farthest) as ACC time headway.
double TauForGap(int gap) { return 0.5 + 0.5 * gap; }

Status ParseSpec(const nlohmann::json& j, WeatherSpec* s) {
  if (!j.is_object() || !j.contains("weather") || !j["weather"].is_string() ||
      !ParseWeather(j["weather"].get<std::string>(), &s->weather)) {
    return Status::InvalidArgument("a weather entry needs \"weather\": " +
                                   JoinWeatherWords("|", "|"));
  }
  if (j.contains("visibility_m")) {
    if (!j["visibility_m"].is_number() || j["visibility_m"].get<double>() <= 0) {
      return Status::InvalidArgument("\"visibility_m\" must be a positive number");
    }
    s->visibility_m = j["visibility_m"].get<double>();
  }
  return Status::Ok();
}

Result<Schedule> LoadSchedule(const std::string& path) {
  Schedule s;
  std::ifstream in(path);
  if (!in) return s;  // no schedule: clear everywhere
  nlohmann::json j = nlohmann::json::parse(in, nullptr, false);
  if (j.is_discarded() || !j.is_object())
    return Status::InvalidArgument(path + ": not a JSON object");
  if (j.contains("default")) {
    if (Status st = ParseSpec(j["default"], &s.fallback); !st.ok())
      return Status::InvalidArgument(path + ": " + st.message());
  }
  for (const auto& seg : j.value("segments", nlohmann::json::array())) {
    WeatherSpec w;
    if (Status st = ParseSpec(seg, &w); !st.ok())
      return Status::InvalidArgument(path + ": " + st.message());
    for (const auto& e : seg.value("edges", nlohmann::json::array()))
      s.by_edge[e.get<std::string>()] = w;
  }
  return s;
}

std::string Msg(const nlohmann::json& j) { return j.dump(); }

}  // namespace

void to_json(nlohmann::json& j, const BridgeStats& s) {
  j = {{"steps", s.steps},       {"telemetry", s.telemetry},   {"frames", s.frames},
       {"commands", s.commands}, {"sim_s", s.sim_s},           {"wall_s", s.wall_s},
       {"cpu_s", s.cpu_s},       {"sumo_cpu_s", s.sumo_cpu_s}, {"render_ms", s.render_ms}};
  j["telemetry_per_s"] = s.wall_s > 0 ? s.telemetry / s.wall_s : 0.0;
  j["frames_per_s"] = s.wall_s > 0 ? s.frames / s.wall_s : 0.0;
  j["cpu_share"] = s.wall_s > 0 ? s.cpu_s / s.wall_s : 0.0;
  j["sumo_cpu_share"] = s.wall_s > 0 ? s.sumo_cpu_s / s.wall_s : 0.0;
}

std::string ScenarioDirectory() {
  if (const char* d = std::getenv("SCADAS_SCENARIO_DIR"); d && *d) return d;
  return SCADAS_SCENARIO_DIR;
}

Result<int> FreeLocalPort() { return sim::FreeTcpPort(); }

struct SimBridge::Impl {
  BridgeOptions o;
  std::unique_ptr<sim::SumoProcess> sumo;
  zmq::context_t ctx{1};
  zmq::socket_t pub{ctx, zmq::socket_type::pub};
  zmq::socket_t rep{ctx, zmq::socket_type::rep};
  std::atomic<bool> stop{false};
  Schedule schedule;
  RoadType fixed_road = RoadType::kUnknown;  // known for the built-in scenarios
  bool buildings = false;
  double sumo_cpu0 = 0;

  // Ego state the bridge keeps (what SUMO cannot tell us back).
  bool ego_seen = false;
  bool ego_present = false;
  int gap = 2;
  bool lane_keeping = true;
  std::map<std::string, double> lane_limit;  // lane id -> m/s
  std::map<std::string, int> edge_lanes;
  std::map<std::string, bool> is_truck;
  Telemetry last;
  nlohmann::json last_leader;  // null or {"id","gap_m","speed_mph"}
  std::optional<SceneFacts> last_facts;
  std::optional<SimulatedDriver> driver;  // works the wipers and lights
  long seq = 0;
  mutable std::mutex stats_mu;
  BridgeStats st;

  sim::TraciClient& c() { return sumo->client(); }

  double MonoNow() const { return o.clock->MonoSeconds(); }

  bool Stopping() const { return stop.load() || (o.stop != nullptr && o.stop->load()); }

  Status Fail(const Status& s) {
    std::string why = s.message();
    // A broken connection usually means sumo is exiting: give it a moment so
    // the message can say how it ended.
    for (int i = 0; i < 50 && s.code() == Status::Code::kUnavailable && sumo->Alive(); ++i) {
      std::this_thread::sleep_for(std::chrono::milliseconds(10));
    }
    if (!sumo->Alive()) why += "; sumo " + sumo->exit_description();
    nlohmann::json t = last;
    t["valid"] = false;
    t["error"] = why;
    t["fatal"] = true;
    t["mono_time_s"] = MonoNow();
    t["sim_time_s"] = last.time_s;
    t["seq"] = ++seq;
    pub.send(zmq::buffer(std::string("telemetry")), zmq::send_flags::sndmore);
    pub.send(zmq::buffer(Msg(t)), zmq::send_flags::dontwait);
    return Status::Unavailable(why);
  }

  Result<double> LaneLimit(const std::string& lane) {
    auto it = lane_limit.find(lane);
    if (it != lane_limit.end()) return it->second;
    Result<double> v = c().GetLaneMaxSpeed(lane);
    if (!v.ok()) return v.status();
    lane_limit[lane] = *v;
    return *v;
  }

  int EdgeLanes(const std::string& edge) {
    auto it = edge_lanes.find(edge);
    if (it != edge_lanes.end()) return it->second;
    int n = 0;
    while (n < 8 && c().GetLaneMaxSpeed(edge + "_" + std::to_string(n)).ok()) ++n;
    edge_lanes[edge] = std::max(1, n);
    return edge_lanes[edge];
  }

  // Reads the ego; kNotFound while it is not in the network.
  Status ReadEgo(double now) {
    Result<std::vector<std::string>> ids = c().GetVehicleIds();
    if (!ids.ok()) return ids.status();
    bool present = std::find(ids->begin(), ids->end(), o.ego_id) != ids->end();
    if (!present) {
      ego_present = false;
      last.valid = false;
      last.time_s = now;
      return Status::NotFound("the ego vehicle '" + o.ego_id + "' is not in the simulation");
    }
    if (!ego_seen) {  // first sight: the ADAS defaults
      ego_seen = true;
      if (Status s = c().SetLaneChangeMode(o.ego_id, kLaneKeepingMode); !s.ok()) return s;
      if (Status s = c().SetTau(o.ego_id, TauForGap(gap)); !s.ok()) return s;
    }
    ego_present = true;
    Telemetry t;
    Result<double> speed = c().GetVehicleDouble(sim::traci::kSpeed, o.ego_id);
    Result<double> maxs = c().GetVehicleDouble(sim::traci::kMaxSpeed, o.ego_id);
    Result<std::string> road = c().GetVehicleString(sim::traci::kRoadId, o.ego_id);
    Result<std::string> lane_id = c().GetVehicleString(sim::traci::kLaneId, o.ego_id);
    Result<int> lane = c().GetVehicleInt(sim::traci::kLaneIndex, o.ego_id);
    Result<double> pos = c().GetVehicleDouble(sim::traci::kLanePosition, o.ego_id);
    for (const Status* s : {&speed.status(), &maxs.status(), &road.status(), &lane_id.status(),
                            &lane.status(), &pos.status()}) {
      if (!s->ok()) return *s;
    }
    t.speed_mph = *speed / kMpsPerMph;
    t.set_speed_mph = std::round(*maxs / kMpsPerMph * 100) / 100;
    Result<double> limit = LaneLimit(*lane_id);
    if (limit.ok()) t.speed_limit_mph = std::round(*limit / kMpsPerMph * 10) / 10;
    t.road_type = fixed_road != RoadType::kUnknown                  ? fixed_road
                  : (t.speed_limit_mph && *t.speed_limit_mph >= 50) ? RoadType::kHighway
                                                                    : RoadType::kUrban;
    t.edge = *road;
    t.lane = *lane;
    t.lanes = EdgeLanes(*road);
    t.pos_m = *pos;
    t.gap = gap;
    t.lane_keeping = lane_keeping;
    t.time_s = now;
    t.valid = true;
    // The driver's wipers and lights, for the weather where the ego is now.
    if (!driver) driver.emplace(o.driver_seed);
    const WeatherSpec w = WeatherAt(t.edge);
    t.signals = driver->Update(now, w.weather, w.visibility_m, o.night);
    last = t;
    Result<std::optional<sim::Leader>> leader = c().GetLeader(o.ego_id, 150);
    last_leader = nullptr;
    if (leader.ok() && *leader) {
      Result<double> ls = c().GetVehicleDouble(sim::traci::kSpeed, (*leader)->id);
      last_leader = {{"id", (*leader)->id},
                     {"gap_m", (*leader)->gap_m},
                     {"speed_mph", ls.ok() ? *ls / kMpsPerMph : 0.0}};
    }
    return Status::Ok();
  }

  WeatherSpec WeatherAt(const std::string& edge) const {
    if (o.weather) return {*o.weather, o.visibility_m};
    return schedule.For(edge);
  }
  WeatherSpec CurrentWeather() const { return WeatherAt(last.edge); }

  void PublishTelemetry() {
    nlohmann::json j = last;
    j["mono_time_s"] = MonoNow();
    j["sim_time_s"] = last.time_s;
    j["seq"] = ++seq;
    j["ego"] = o.ego_id;
    j["leader"] = last_leader;
    WeatherSpec w = CurrentWeather();
    j["weather"] = ToString(w.weather);
    j["scene"] = last_facts ? nlohmann::json(*last_facts) : nlohmann::json();
    if (!ego_present)
      j["error"] = "the ego vehicle '" + o.ego_id + "' is not in the simulation yet";
    pub.send(zmq::buffer(std::string("telemetry")), zmq::send_flags::sndmore);
    pub.send(zmq::buffer(Msg(j)), zmq::send_flags::dontwait);
    std::lock_guard<std::mutex> l(stats_mu);
    ++st.telemetry;
  }

  Status PublishFrame() {
    Result<sim::Position2D> me = c().GetVehiclePosition(o.ego_id);
    Result<double> angle = c().GetVehicleDouble(sim::traci::kAngle, o.ego_id);
    Result<std::vector<std::string>> ids = c().GetVehicleIds();
    if (!me.ok()) return me.status();
    if (!angle.ok()) return angle.status();
    if (!ids.ok()) return ids.status();
    // SUMO's angle: degrees clockwise from north; positions are front bumpers.
    const double a = *angle * M_PI / 180;
    const double fx = std::sin(a), fy = std::cos(a);
    CameraView v;
    v.road_type = last.road_type == RoadType::kHighway ? RoadType::kHighway : RoadType::kUrban;
    v.lanes = EdgeLanes(last.edge);
    v.ego_lane = std::clamp(last.lane, 0, v.lanes - 1);
    v.buildings = buildings;
    WeatherSpec w = CurrentWeather();
    v.weather = w.weather;
    v.fog_beta = w.visibility_m ? 3.912 / *w.visibility_m : 0;
    v.night = o.night;
    v.seed = static_cast<std::uint32_t>(seq + 1);
    for (const std::string& id : *ids) {
      if (id == o.ego_id) continue;
      Result<sim::Position2D> p = c().GetVehiclePosition(id);
      if (!p.ok()) return p.status();
      double dx = p->x - me->x, dy = p->y - me->y;
      double ahead = dx * fx + dy * fy;
      double left = -dx * fy + dy * fx;
      if (ahead < 5 || ahead > kMaxDrawDistanceM || std::abs(left) > 15) continue;
      auto tr = is_truck.find(id);
      if (tr == is_truck.end()) {
        Result<std::string> type = c().GetVehicleString(sim::traci::kTypeId, id);
        tr = is_truck.emplace(id, type.ok() && type->find("truck") != std::string::npos).first;
      }
      CameraVehicle cv;
      cv.truck = tr->second;
      cv.distance_m = ahead - (cv.truck ? 12 : 4.5);
      cv.lateral_m = left;
      v.vehicles.push_back(cv);
    }
    const Stopwatch render(*o.clock);
    Result<RenderedFrame> f = RenderCameraFrame(v);
    const double ms = render.ms();
    if (!f.ok()) return f.status();
    last_facts = f->facts;
    nlohmann::json h{{"seq", ++seq},  {"mono_time_s", MonoNow()}, {"sim_time_s", last.time_s},
                     {"valid", true}, {"encoding", "jpeg"},       {"width", 640},
                     {"height", 360}, {"truth", f->truth},        {"ego", last}};
    pub.send(zmq::buffer(std::string("frame")), zmq::send_flags::sndmore);
    pub.send(zmq::buffer(Msg(h)), zmq::send_flags::sndmore);
    pub.send(zmq::buffer(f->jpeg), zmq::send_flags::dontwait);
    std::lock_guard<std::mutex> l(stats_mu);
    st.render_ms =
        (st.render_ms * static_cast<double>(st.frames) + ms) / static_cast<double>(st.frames + 1);
    ++st.frames;
    return Status::Ok();
  }

  // Makes SUMO's ego match one telemetry field of `want` and keeps it in
  // `last`; `applied` gains what SUMO was told beyond the field itself.
  Status Realise(const std::string& field, const Telemetry& want, nlohmann::json* applied) {
    Status s;
    if (field == "set_speed_mph") {
      s = c().SetMaxSpeed(o.ego_id, *want.set_speed_mph * kMpsPerMph);
      if (s.ok()) last.set_speed_mph = want.set_speed_mph;
    } else if (field == "gap") {
      s = c().SetTau(o.ego_id, TauForGap(want.gap));
      (*applied)["time_headway_s"] = TauForGap(want.gap);
      if (s.ok()) gap = last.gap = want.gap;
    } else if (field == "lane_keeping") {
      s = c().SetLaneChangeMode(o.ego_id,
                                want.lane_keeping ? kLaneKeepingMode : kFreeLaneChangeMode);
      if (s.ok()) lane_keeping = last.lane_keeping = want.lane_keeping;
    } else if (field == "lane") {
      // Held for a while so SUMO's own lane changing does not undo it at once.
      s = c().ChangeLane(o.ego_id, want.lane, kHoldChangedLaneS);
    } else {
      return Status::Unimplemented("the simulator cannot set '" + field + "'");
    }
    return s;
  }

  // Applies one request; a TraCI failure is returned so the loop can stop.
  nlohmann::json Handle(const std::string& body, Status* traci) {
    nlohmann::json out{{"id", nullptr},
                       {"ok", false},
                       {"mono_time_s", MonoNow()},
                       {"sim_time_s", last.time_s},
                       {"valid", ego_present}};
    Result<FunctionCall> call = DecodeCommandRequest(body, &out["id"]);
    if (!call.ok()) {
      out["error"] = call.status().message();
      return out;
    }
    if (!ego_present) {
      out["error"] = "the ego vehicle '" + o.ego_id + "' is not in the simulation";
      return out;
    }
    if (Status s = ValidateFunctionCall(*call, last); !s.ok()) {
      out["error"] = s.message();
      return out;
    }
    // The table says what state the call sets; this bridge carries each
    // field of it out through TraCI.
    const AdasFunctionSpec* f = FindAdasFunction(call->name);
    Telemetry want = last;
    nlohmann::json applied = f != nullptr && f->apply ? f->apply(*call, &want) : nullptr;
    if (!applied.is_object() || applied.empty()) {
      out["error"] = "the vehicle has no function '" + call->name + "'";
      return out;
    }
    Status s;
    const nlohmann::json fields = applied;
    for (const auto& [field, value] : fields.items()) {
      if (s = Realise(field, want, &applied); !s.ok()) break;
    }
    if (!s.ok()) {
      out["error"] = "SUMO did not apply " + call->name + ": " + s.message();
      if (s.code() == Status::Code::kUnavailable) *traci = s;
      return out;
    }
    out["ok"] = true;
    out["applied"] = applied;
    std::lock_guard<std::mutex> l(stats_mu);
    ++st.commands;
    return out;
  }

  // Answers every waiting request.
  Status ServeCommands() {
    while (true) {
      zmq::message_t m;
      if (!rep.recv(m, zmq::recv_flags::dontwait)) return Status::Ok();
      Status traci;
      nlohmann::json r = Handle(m.to_string(), &traci);
      rep.send(zmq::buffer(Msg(r)), zmq::send_flags::none);
      if (!traci.ok()) return traci;
    }
  }
};

SimBridge::SimBridge(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}

SimBridge::~SimBridge() = default;

Result<std::unique_ptr<SimBridge>> SimBridge::Start(const BridgeOptions& o) {
  auto impl = std::make_unique<Impl>();
  impl->o = o;
  std::string cfg = o.sumocfg;
  if (cfg.empty()) {
    if (o.scenario != "highway" && o.scenario != "downtown") {
      return Status::InvalidArgument("unknown scenario '" + o.scenario +
                                     "' (expected highway or downtown, or --sumocfg FILE)");
    }
    cfg = ScenarioDirectory() + "/" + o.scenario + ".sumocfg";
    Result<Schedule> s = LoadSchedule(ScenarioDirectory() + "/" + o.scenario + ".weather.json");
    if (!s.ok()) return s.status();
    impl->schedule = *s;
    impl->fixed_road = o.scenario == "highway" ? RoadType::kHighway : RoadType::kUrban;
    impl->buildings = o.scenario == "downtown";
  }
  if (!std::filesystem::exists(cfg)) return Status::NotFound("SUMO config not found: " + cfg);
  if (o.telemetry_hz <= 0 || o.frame_hz < 0 || o.pace < 0) {
    return Status::InvalidArgument("rates must be positive and pace >= 0");
  }
  try {
    impl->pub.set(zmq::sockopt::linger, 0);
    impl->rep.set(zmq::sockopt::linger, 0);
    impl->pub.set(zmq::sockopt::sndhwm, 100);
    impl->pub.bind(o.pub_endpoint);
    impl->rep.bind(o.rep_endpoint);
  } catch (const zmq::error_t& e) {
    return Status::IOError("cannot bind the bridge sockets (" + o.pub_endpoint + ", " +
                           o.rep_endpoint + "): " + e.what() +
                           " (is another `scadas sim` running? pick other ports)");
  }
  sim::SumoLaunch launch;
  launch.binary = o.sumo_binary;
  launch.args = {"-c", cfg, "--xml-validation", "never"};
  Result<std::unique_ptr<sim::SumoProcess>> p = sim::SumoProcess::Start(launch);
  if (!p.ok()) return p.status();
  impl->sumo = std::move(*p);
  return std::unique_ptr<SimBridge>(new SimBridge(std::move(impl)));
}

Status SimBridge::Run() {
  Impl& m = *impl_;
  double wall0 = m.MonoNow(), cpu0 = CpuSeconds();
  double next_tel = 0, next_frame = 0;
  double pace_wall0 = -1, pace_sim0 = 0, absent_since = -1;
  Status result;
  auto finish = [&](Status s) {
    std::lock_guard<std::mutex> l(m.stats_mu);
    m.st.wall_s = m.MonoNow() - wall0;
    m.st.cpu_s = CpuSeconds() - cpu0;
    double sumo_cpu = ProcessCpuSeconds(m.sumo->pid());
    if (sumo_cpu > 0) m.st.sumo_cpu_s = sumo_cpu - m.sumo_cpu0;
    return s;
  };
  while (!m.Stopping()) {
    if (Status s = m.c().SimulationStep(0); !s.ok()) return finish(m.Fail(s));
    Result<double> now = m.c().GetTime();
    if (!now.ok()) return finish(m.Fail(now.status()));
    {
      std::lock_guard<std::mutex> l(m.stats_mu);
      ++m.st.steps;
      m.st.sim_s = *now;
    }
    const bool seen_before = m.ego_seen;
    Status ego = m.ReadEgo(*now);
    if (!seen_before && m.ego_seen) {
      // Rates and CPU are measured from here: before the ego enters, SUMO runs
      // unpaced and nothing is rendered.
      std::lock_guard<std::mutex> l(m.stats_mu);
      wall0 = m.MonoNow();
      cpu0 = CpuSeconds();
      m.sumo_cpu0 = ProcessCpuSeconds(m.sumo->pid());
      m.st.telemetry = 0;
    }
    if (!ego.ok() && ego.code() != Status::Code::kNotFound) return finish(m.Fail(ego));
    // The route ended (a teleport hides the ego for a moment only).
    if (m.ego_present) absent_since = -1;
    if (!m.ego_present && m.ego_seen) {
      if (absent_since < 0) absent_since = *now;
      if (*now - absent_since > 60) return finish(Status::Ok());
    }
    if (*now + 1e-9 >= next_tel) {
      m.PublishTelemetry();
      next_tel = *now + 1 / m.o.telemetry_hz;
    }
    if (m.ego_present && m.o.frame_hz > 0 && *now + 1e-9 >= next_frame) {
      if (Status s = m.PublishFrame(); !s.ok()) return finish(m.Fail(s));
      next_frame = *now + 1 / m.o.frame_hz;
    }
    if (Status s = m.ServeCommands(); !s.ok()) return finish(m.Fail(s));
    if (m.o.max_sim_s > 0 && *now >= m.o.max_sim_s) break;
    // Pace simulated time against the wall clock once the ego drives, still
    // answering commands while waiting.
    if (m.ego_present && m.o.pace > 0) {
      double wall = m.MonoNow();
      if (pace_wall0 < 0) {
        pace_wall0 = wall;
        pace_sim0 = *now;
      }
      double due = pace_wall0 + (*now - pace_sim0) / m.o.pace;
      while (wall < due && !m.Stopping()) {
        zmq::pollitem_t items[] = {{static_cast<void*>(m.rep), 0, ZMQ_POLLIN, 0}};
        try {
          zmq::poll(items, 1,
                    std::chrono::milliseconds(std::max(1, static_cast<int>((due - wall) * 1000))));
        } catch (const zmq::error_t& e) {
          // A signal landed on this thread (Ctrl-C): the loop condition reads
          // the stop flag its handler set. Not an error.
          if (e.num() != EINTR) return finish(m.Fail(Status::Internal(e.what())));
        }
        if (Status s = m.ServeCommands(); !s.ok()) return finish(m.Fail(s));
        wall = m.MonoNow();
      }
    }
  }
  return finish(result);
}

void SimBridge::RequestStop() { impl_->stop.store(true); }

BridgeStats SimBridge::stats() const {
  std::lock_guard<std::mutex> l(impl_->stats_mu);
  return impl_->st;
}

pid_t SimBridge::sumo_pid() const { return impl_->sumo ? impl_->sumo->pid() : -1; }

}  // namespace scadas
