// The scene belief (see scene_belief.hpp).
#include "scadas/agent/scene_belief.hpp"

#include <algorithm>
#include <cmath>
#include <nlohmann/json.hpp>
#include <vector>

#include "scadas/core/road_conditions.hpp"
#include "scadas/memory/scene_memory.hpp"  // kSameVisibilityFactor

namespace scadas {
namespace {

void Normalise(std::vector<double>* v) {
  std::vector<double>& p = *v;
  const double n = static_cast<double>(p.size());
  double sum = 0;
  for (double x : p) sum += x;
  if (sum <= 0 || !std::isfinite(sum)) {
    for (double& x : p) x = 1.0 / n;
    return;
  }
  for (double& x : p) x /= sum;
}

// Whether any weather the road is slippery in is a real possibility.
bool SlipperyPlausible(const std::vector<double>& p, double plausible) {
  for (const WeatherRow& r : WeatherTable()) {
    if (r.Slippery() && p[r.index] >= plausible) return true;
  }
  return false;
}

// The slippery road a doubt assumes, in order: the planned weather, when it
// falls on the road (rain, snow); the likeliest plausible one that does; the
// planned one that veils the view (fog); the likeliest plausible slippery one.
// Null: no slippery road is plausible.
const WeatherRow* AssumedSurface(const std::vector<double>& p, double plausible, Weather planned) {
  for (const bool falls : {true, false}) {
    const WeatherRow* r = FindWeather(planned);
    if (r && r->Slippery() && r->veils_view != falls) return r;
    const WeatherRow* likeliest = nullptr;
    for (const WeatherRow& w : WeatherTable()) {
      if (w.Slippery() && (!falls || !w.veils_view) && p[w.index] >= plausible &&
          (likeliest == nullptr || p[w.index] > p[likeliest->index])) {
        likeliest = &w;
      }
    }
    if (likeliest) return likeliest;
  }
  return nullptr;
}

}  // namespace

FrameEvidence FrameEvidence::From(const SceneAnalysis& a, double time_s, const std::string& road) {
  FrameEvidence e;
  e.time_s = time_s;
  e.road = road;
  e.weather_p = a.weather_p;
  e.unsure = a.unsure;
  e.visibility_m = a.facts.visibility_m;
  e.light = a.facts.light;
  e.road_type = a.facts.road_type;
  e.facts = a.facts;
  e.source = "vision";
  return e;
}

FrameEvidence FrameEvidence::FromFacts(const SceneFacts& f, double time_s, const std::string& road,
                                       double confidence, const std::string& source) {
  FrameEvidence e;
  e.time_s = time_s;
  e.road = road;
  e.weather_p = WeatherProbabilities::FromCall(f.weather, confidence);
  e.unsure = f.weather == Weather::kUnknown;
  e.visibility_m = f.visibility_m;
  e.light = f.light;
  e.road_type = f.road_type;
  e.facts = f;
  e.source = source;
  if (source == "replay") {
    e.exact = true;
    e.weather_p = WeatherProbabilities::FromCall(f.weather, 1.0);
  }
  return e;
}

SceneBelief::SceneBelief(BeliefParams params) : params_(params) {}

void SceneBelief::Reset(const std::string& why) {
  const int resets = resets_ + 1;
  const CarSignals signals = signals_;  // the car's, not the view's
  *this = SceneBelief(params_);
  resets_ = resets;
  last_reset_ = why;
  signals_ = signals;
  cam_ = Flat(signals_.outside_temp_c);  // a freezing thermometer makes snow as ready as any
  Recombine();
}

void SceneBelief::ObserveSignals(const CarSignals& s) {
  signals_ = s;
  Recombine();
}

bool SceneBelief::SignalEvidence() const {
  if (driver_weather_ || exact_) return false;
  const std::vector<double> l = SignalLikelihood();
  // Evidence only when the signals tell the weathers apart: a near-flat
  // likelihood leaves the camera's belief as it is.
  const double hi = *std::max_element(l.begin(), l.end());
  const double lo = *std::min_element(l.begin(), l.end());
  return lo > 0 && hi / lo >= params_.signal_min_ratio;
}

std::vector<double> SceneBelief::SignalLikelihood() const {
  std::vector<double> l(WeatherCount(), 1.0);
  const CarSignals& s = signals_;
  // Off (or unknown) is no evidence: only what is on multiplies in.
  for (const WeatherRow& r : WeatherTable()) {
    double& li = l[r.index];
    if (s.wipers && *s.wipers != Wipers::kOff) {
      li *= *s.wipers == Wipers::kHigh  ? r.wipers_high
            : *s.wipers == Wipers::kLow ? r.wipers_low
                                        : r.wipers_intermittent;
      // A rain sensor wipes only for water on the glass.
      if (s.wipers_auto.value_or(false) && !r.Slippery()) li *= params_.wipers_auto_dry_factor;
    }
    if (s.fog_lights.value_or(false)) li *= r.fog_lights;
  }
  // Headlights are not weighed: at night everyone has them on, by day many
  // drive with them always (habit, lights that come on under a dark sky), so
  // they tell rain or fog from clear by a factor of 1.2-1.3 at most. Even
  // that nudge, on a belief resting on one remembered view, made fog
  // "plausible" on a clear road (demo downtown, driver 3, lap 3: 15 mph
  // instead of 25): too little to know, enough to wander.
  return l;
}

void SceneBelief::Recombine() {
  const std::vector<double> l = SignalLikelihood();
  const bool weigh = SignalEvidence();  // else the camera's belief as it is
  // Wipers or fog lights are direct evidence the camera may have missed:
  // its confidence does not veto them.
  const double trust = std::clamp(params_.camera_trust, 0.0, 1.0);
  const std::vector<double> unseen = Flat(signals_.outside_temp_c);
  for (size_t i = 0; i < cam_.size(); ++i) {
    // The signal is a state of now, weighed once on the camera's belief of
    // now: it neither compounds frame by frame nor fades while it holds.
    p_[i] = weigh ? (trust * cam_[i] + (1 - trust) * unseen[i]) * l[i] : cam_[i];
    // The thermometer rules out what cannot fall in air this warm (snow),
    // on its own: it is no evidence among the others (a warm day says
    // nothing of rain or fog), so it does not open the camera to them.
    const std::optional<double>& temp = signals_.outside_temp_c;
    if (temp && *temp > WeatherTable()[i].max_temp_c) p_[i] *= params_.too_warm_factor;
  }
  Normalise(&p_);
}

void SceneBelief::Widen(const std::string& why) {
  const double w = params_.widen;
  const std::vector<double> unseen = Flat(signals_.outside_temp_c);
  for (size_t i = 0; i < cam_.size(); ++i) cam_[i] = (1 - w) * cam_[i] + w * unseen[i];
  p_night_ = (1 - w) * p_night_ + w / 2;
  vis_.clear();
  frames_ = 0;
  surprises_ = 0;
  driver_weather_.reset();
  ++resets_;
  last_reset_ = why;
  Recombine();
}

std::optional<double> SceneBelief::Median() const {
  if (vis_.empty()) return std::nullopt;
  std::vector<double> v;
  v.reserve(vis_.size());
  for (const VisSample& s : vis_) v.push_back(s.m);
  std::sort(v.begin(), v.end());
  const size_t n = v.size();
  return n % 2 ? v[n / 2] : std::sqrt(v[n / 2 - 1] * v[n / 2]);  // geometric: errors are factors
}

void SceneBelief::Observe(const FrameEvidence& e) {
  // A sharp change of view: another road, or (below) a frame far outside the
  // interval twice running. What was believed of the old view is weakened.
  // Another road is another view: the belief starts again from this frame
  // (the simulator's weather, like a real valley's fog, is per road).
  if (!e.road.empty() && !road_.empty() && e.road != road_) Reset("another road (" + e.road + ")");
  if (!e.road.empty()) road_ = e.road;
  if (e.visibility_m && *e.visibility_m > 0) {
    const std::optional<double> mid = Median();
    const double tol = params_.visibility_error * params_.visibility_error;
    if (mid && vis_.size() >= 2 && (*e.visibility_m > *mid * tol || *e.visibility_m < *mid / tol)) {
      if (++surprises_ >= 2) Widen("the view changed sharply");
    } else {
      surprises_ = 0;
    }
  }

  const double dt = last_time_ ? std::max(0.0, e.time_s - *last_time_) : 0;
  const double hop = 1 - std::exp(-dt / std::max(1e-6, params_.weather_persistence_s));
  // Sticky transitions: a change is possible but rare between two frames.
  const int n = WeatherCount();
  std::vector<double> prior(n);
  // The hop goes to each other weather as readily as a belief that has seen
  // nothing takes it (Flat: snow a tenth as readily).
  const std::vector<double> unseen = Flat(signals_.outside_temp_c);
  for (int i = 0; i < n; ++i) {
    prior[i] = cam_[i] * (1 - hop) + (1 - cam_[i]) * hop * unseen[i] / (1 - unseen[i]);
  }
  const double flat = 1.0 / n;
  bool evidence = false;  // a flat frame is no evidence either
  for (int i = 0; i < n; ++i) evidence = evidence || std::abs(e.weather_p.p[i] - flat) >= 1e-9;
  evidence = evidence && !e.unsure;
  for (int i = 0; i < n; ++i) {
    // An exact reading (the truth given) is certain; a frame never is.
    const double q = e.exact ? e.weather_p.p[i] : std::max(params_.frame_floor, e.weather_p.p[i]);
    cam_[i] = prior[i] * (evidence ? (e.exact ? q : std::pow(q, params_.frame_weight)) : 1.0);
  }
  Normalise(&cam_);

  double night = p_night_ * (1 - hop) + (1 - p_night_) * hop;
  if (e.exact && e.light != Light::kUnknown) {
    night = e.light == Light::kNight ? 1 : 0;
  } else if (e.light != Light::kUnknown) {
    const double hit = std::pow(1 - params_.frame_floor, params_.frame_weight);
    const double miss = std::pow(params_.frame_floor, params_.frame_weight);
    std::vector<double> l = {(1 - night) * (e.light == Light::kDay ? hit : miss),
                             night * (e.light == Light::kNight ? hit : miss)};
    Normalise(&l);
    night = l[1];
  }
  p_night_ = night;

  if (e.visibility_m && *e.visibility_m > 0) vis_.push_back({e.time_s, *e.visibility_m});
  while (!vis_.empty() && (e.time_s - vis_.front().time_s > params_.window_s ||
                           static_cast<int>(vis_.size()) > params_.max_frames)) {
    vis_.pop_front();
  }
  if (frames_ == 0) first_time_ = e.time_s;
  ++frames_;
  last_time_ = e.time_s;
  newest_ = e.facts;
  if (e.road_type != RoadType::kUnknown) newest_.road_type = e.road_type;
  source_ = e.source;
  exact_ = e.exact;
  Recombine();
}

bool SceneBelief::WetPossible() const {
  if (driver_weather_) return WetsTheRoad(*driver_weather_);
  return SlipperyPlausible(p_, params_.plausible);
}

void SceneBelief::TellWeather(Weather w, double time_s) {
  if (w == Weather::kUnknown) return;
  driver_weather_ = w;
  const int n = WeatherCount();
  for (int i = 0; i < n; ++i) cam_[i] = WeatherAt(i) == w ? 0.98 : 0.02 / (n - 1);
  if (!last_time_) last_time_ = time_s;
  Recombine();  // the driver's word: the signals no longer weigh in
}

BeliefSnapshot SceneBelief::Snapshot() const {
  BeliefSnapshot s;
  s.weather.p = p_;
  s.camera_weather.p = cam_;
  s.signals = signals_;
  if (SignalEvidence()) {
    WeatherProbabilities l;
    l.p = SignalLikelihood();
    Normalise(&l.p);
    s.signals_likelihood = l;
  }
  if (driver_weather_) {
    s.weather_call = *driver_weather_;
  } else if (frames_ > 0 || resets_ > 0 || SignalEvidence()) {
    const int best = static_cast<int>(std::max_element(p_.begin(), p_.end()) - p_.begin());
    // A near-flat belief names no weather.
    if (p_[best] >= 0.4) s.weather_call = WeatherAt(best);
  }
  s.p_night = p_night_;
  if (frames_ > 0 && std::abs(p_night_ - 0.5) > 0.1)
    s.light = p_night_ > 0.5 ? Light::kNight : Light::kDay;
  if (std::optional<double> mid = Median()) {
    s.visibility_mid_m = *mid;
    s.visibility_low_m = *mid / Error();
    s.visibility_high_m = *mid * Error();
  }
  s.frames = frames_;
  s.span_s = frames_ > 0 && last_time_ ? *last_time_ - first_time_ : 0;
  s.resets = resets_;
  s.last_reset = last_reset_;
  s.driver_weather = driver_weather_;
  s.source = source_;
  s.assumes_wet = WetPossible() && !WetsTheRoad(s.weather_call);
  return s;
}

SceneFacts SceneBelief::MostLikely() const {
  const BeliefSnapshot s = Snapshot();
  SceneFacts f = newest_;
  f.weather = s.weather_call;
  if (s.light != Light::kUnknown) f.light = s.light;
  f.visibility_m = s.visibility_mid_m;
  if (f.visibility_m) f.visibility_m = std::round(*f.visibility_m);
  return f;
}

SceneFacts SceneBelief::WorstPlausible(const Telemetry& t, const SpeedPolicyParams& policy) const {
  const BeliefSnapshot s = Snapshot();
  SceneFacts base = MostLikely();
  if (s.visibility_low_m) base.visibility_m = std::round(*s.visibility_low_m);
  if (p_night_ >= params_.plausible && base.light != Light::kUnknown) base.light = Light::kNight;
  if (driver_weather_) {
    base.weather = *driver_weather_;
    return base;
  }
  // Every weather that is a real possibility; the one the policy is slowest for.
  SceneFacts worst = base;
  int slowest = RecommendSpeed(base, t, policy).speed_mph;
  for (int i = 0; i < WeatherCount(); ++i) {
    if (p_[i] < params_.plausible) continue;
    SceneFacts f = base;
    f.weather = WeatherAt(i);
    const int v = RecommendSpeed(f, t, policy).speed_mph;
    if (v < slowest) {
      slowest = v;
      worst = f;
    }
  }
  return worst;
}

bool SceneBelief::SameConditions(const SceneFacts& stored) const {
  const BeliefSnapshot s = Snapshot();
  const SceneFacts now = MostLikely();
  // Given facts are the truth: the plain rule, no error to allow for.
  if (exact_) return scadas::SameConditions(stored, now);
  if (stored.road_type != RoadType::kUnknown && now.road_type != RoadType::kUnknown &&
      stored.road_type != now.road_type) {
    return false;
  }
  // Light and weather with hysteresis: what was stored is still "the same"
  // while the belief gives it a fair chance.
  if (stored.light != Light::kUnknown) {
    const double p = stored.light == Light::kNight ? p_night_ : 1 - p_night_;
    if (p < params_.same_weather_floor) return false;
  }
  if (driver_weather_) {
    if (stored.weather != *driver_weather_) return false;
  } else if (stored.weather == Weather::kUnknown) {
    if (s.weather_call != Weather::kUnknown) return false;
  } else if (p_[WeatherIndex(stored.weather)] < params_.same_weather_floor) {
    return false;
  }
  // A dry road stored is not the same as a wet one now possible (and the
  // reverse): the revisit must not reuse a dry-road choice in doubt.
  const bool stored_wet = WetsTheRoad(stored.weather);
  if (!driver_weather_ && stored_wet != WetPossible()) return false;
  // Visibility: two estimates each within the error of the truth can be the
  // error squared apart; inside that is wander, not a change.
  if (stored.visibility_m.has_value() != now.visibility_m.has_value()) return false;
  if (stored.visibility_m && now.visibility_m) {
    const double e = Error();
    const double tol = std::max(kSameVisibilityFactor, e * e);
    const double lo = std::min(*stored.visibility_m, *now.visibility_m);
    const double hi = std::max(*stored.visibility_m, *now.visibility_m);
    if (lo <= 0 || hi / lo > tol) return false;
  }
  return true;
}

std::string SceneBelief::DoubtClause(Weather planned) const {
  if (driver_weather_) return "";
  const BeliefSnapshot s = Snapshot();
  const WeatherRow* surface = AssumedSurface(p_, params_.plausible, planned);
  std::vector<std::string> parts;  // each clause says what is assumed and why
  // The car's own signals first: they say why more plainly than a doubt.
  const SignalWords signal = SignalClauses(s, params_, WetPossible() ? surface : nullptr);
  if (!signal.wipers.empty()) parts.push_back(signal.wipers);
  if (!signal.fog_lights.empty()) parts.push_back(signal.fog_lights);
  if (!signal.wipers.empty()) {
    // The wipers already say why the road is taken as slippery.
  } else if (surface && !surface->veils_view && p_[surface->index] >= params_.plausible &&
             s.weather_call != surface->weather) {
    // Rain (or snow) is possible but not what the camera mostly sees.
    parts.push_back("I can't tell for sure whether it's " + std::string(surface->it_is) +
                    ", so I'm assuming a " + std::string(surface->surface));
  } else if (s.assumes_wet && signal.fog_lights.empty()) {
    parts.push_back("I can't tell for sure whether the road is dry, so I'm assuming a wet one");
  }
  if (s.visibility_low_m && s.visibility_mid_m && Error() > 1.05 && *s.visibility_mid_m < 1000) {
    parts.push_back("visibility looks like " + VisibilityWords(*s.visibility_mid_m) +
                    ", but I can't measure it exactly, so I'm planning for " +
                    VisibilityWords(*s.visibility_low_m));
  }
  std::string out;
  for (const std::string& p : parts) {
    if (p.empty()) continue;
    out += (out.empty() ? "" : "; ") + p;
  }
  return out;
}

}  // namespace scadas
