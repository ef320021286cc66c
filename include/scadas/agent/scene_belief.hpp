// SceneBelief: what the agent believes about the road ahead, fused over the
// camera frames of the last seconds instead of read off the newest one.
//
// One frame is a noisy reading: its weather call can be wrong with a high
// confidence, and its visibility estimate is within a factor of about 1.5 of
// the truth (vision eval: 97.5 % of fog frames). Fog does not change in half a
// second, so each frame is fused into a belief:
//   - weather: a probability over the known weathers, a forward filter with
//     sticky transitions (the weather rarely changes between two frames) and
//     tempered frame likelihoods (consecutive frames are not independent);
//     a frame the analyser is unsure of is no weather evidence at all;
//   - visibility: a robust interval over the last seconds (the median of the
//     frames, widened by the estimator's measured error);
//   - light: day or night, the same filter with two states.
//   - the car's own signals (wipers, fog lights): the newest
//     state, weighed on the camera's belief when it is read, never folded
//     into the filter (a state seen at every frame is one witness, not one a
//     frame); a signal that is off is no evidence (a driver forgets).
// The belief starts again on another road, and widens (weather toward flat,
// the visibility window restarted) when the view changes sharply: a frame far
// outside the interval twice in a row (a tunnel, fog lifting). A driver's answer ("it is
// raining") is a fact for this place and time and overrides the camera.
//
// A turn reads the belief: MostLikely() is what it says it sees, and
// WorstPlausible() is what the speed policy plans for (the low end of the
// visibility interval; a wet road whenever rain or fog is a real possibility).
// SameConditions() is the revisit rule's "nothing changed here", judged with
// the estimator's error and with hysteresis.
//
//   SceneBelief belief;
//   belief.Observe(FrameEvidence::From(analysis, t_s, edge));  // every frame
//   BeliefSnapshot s = belief.Snapshot();                      // at the turn
//
// Not thread-safe: one owner (the agent) feeds and reads it.
#pragma once

#include <deque>
#include <nlohmann/json_fwd.hpp>
#include <optional>
#include <string>
#include <vector>

#include "scadas/core/belief_snapshot.hpp"
#include "scadas/core/scene.hpp"
#include "scadas/core/scene_analyzer.hpp"
#include "scadas/core/speed_policy.hpp"

namespace scadas {

struct BeliefParams {
  // Visibility samples older than this (seconds, the frames' clock) leave
  // the interval; at most max_frames are kept.
  double window_s = 12;
  int max_frames = 12;
  // The visibility estimator's error factor: a frame's estimate is within
  // x/÷ this of the truth (vision eval: 97.5 % of fog frames within 1.5).
  double visibility_error = 1.5;
  // Mean time the weather (and the light) stays as it is; the per-frame
  // chance of a change is 1 - exp(-dt / weather_persistence_s).
  double weather_persistence_s = 60;
  // Exponent on a frame's probabilities: frames a second apart see the same
  // sky, so ten of them are not ten independent witnesses.
  double frame_weight = 0.6;
  // A frame's probabilities are clamped to this floor (no frame is certain).
  double frame_floor = 0.02;
  // A weather at least this probable is a real possibility (plan for it).
  double plausible = 0.15;
  // Hysteresis of the revisit rule: a stored weather still counts as "the
  // same" unless the belief gives it less than this.
  double same_weather_floor = 0.2;
  // A sharp view change widens the weather belief by mixing this much of a
  // flat distribution into it.
  double widen = 0.5;

  // The car's own signals: P(signal on | weather), the chance that a
  // driver has it so in each weather, is in each weather's row of the
  // road-conditions table (road_conditions.cpp). Only a signal that is on is
  // evidence: wipers off or fog lights off prove nothing (a driver forgets, a
  // drizzle does not call for wipers yet), so "off" weighs every weather alike.
  // A rain sensor wipes only for water on the glass: a dry-weather wipe is
  // this much rarer than a driver's.
  double wipers_auto_dry_factor = 0.3;
  // A weather in air warmer than its row's max_temp_c (snow above 4 C) keeps
  // this share of its probability.
  double too_warm_factor = 0.01;
  // Headlights are carried but not weighed: at night everyone has them on,
  // by day many drive with them always (habit, automatic lights under a
  // dark sky): at most a 1.2-1.3 nudge toward rain or fog, which on a
  // belief resting on one remembered view made fog "plausible" on a clear
  // road (docs/belief.md). Too little to know, enough to wander.
  // When wipers or fog lights are on, the camera's weather belief is
  // trusted up to this much (the rest flat) before they weigh in: a camera
  // reads real photos confidently wrong (issue 25: 16 of 84 wrong at
  // confidence >= 0.8), wipers are water on the glass. With 0.8 no weather
  // is below 0.067 before the signals.
  double camera_trust = 0.8;
  // The signals weigh in only when they tell the weathers apart by at least
  // this ratio.
  double signal_min_ratio = 1.1;
};

// One frame's reading, as the belief takes it.
struct FrameEvidence {
  double time_s = 0;  // the frame's time (simulated or session seconds)
  std::string road;   // map anchor of the frame (SUMO edge), "" if unknown
  WeatherProbabilities weather_p;
  bool unsure = false;  // the analyser does not know this picture: no weather evidence
  std::optional<double> visibility_m;
  Light light = Light::kUnknown;
  RoadType road_type = RoadType::kUnknown;
  SceneFacts facts;               // the rest (traffic, lanes...), taken from the newest frame
  std::string source = "vision";  // "vision", "memory" (a stored view) or "replay"
  // The facts are the truth, not an estimate (a replay line's scene): no
  // estimator error on the visibility, and the weather call is certain.
  bool exact = false;

  static FrameEvidence From(const SceneAnalysis& a, double time_s, const std::string& road);
  // Facts given directly (replay, --frame's scene, a stored view): one
  // reading whose weather call is taken at `confidence`.
  static FrameEvidence FromFacts(const SceneFacts& f, double time_s, const std::string& road,
                                 double confidence, const std::string& source);
};

class SceneBelief {
 public:
  explicit SceneBelief(BeliefParams params = {});

  void Observe(const FrameEvidence& e);
  // The car's signals now (from the turn's telemetry): they replace the
  // previous ones and are weighed on the camera's belief whenever it is read.
  // They are about the car, not the view: a reset keeps them.
  void ObserveSignals(const CarSignals& s);
  // The driver said what the weather is (a fact here and now): it overrides
  // the camera until the view changes sharply.
  void TellWeather(Weather w, double time_s);
  void Reset(const std::string& why);

  // Nothing to go by: no frame, no word from the driver, no signal that is on.
  bool empty() const { return frames_ == 0 && !driver_weather_ && !SignalEvidence(); }
  BeliefSnapshot Snapshot() const;
  // What the agent says it sees: the likeliest weather and light, the middle
  // of the visibility interval, the newest frame's other facts.
  SceneFacts MostLikely() const;
  // What the speed policy plans for: the low end of the visibility interval,
  // and rain whenever rain or fog is a real possibility (fog's own
  // visibility still binds through the interval).
  // Of the plausible weathers (and night, when plausible), the one the
  // policy is slowest for.
  SceneFacts WorstPlausible(const Telemetry& t, const SpeedPolicyParams& policy = {}) const;
  // The revisit rule: facts stored at this place then are the same
  // conditions as the belief now, within the estimator's error (stored
  // visibility inside the interval widened by the error once more) and with
  // hysteresis on the weather (a stored weather the belief still gives
  // same_weather_floor is not a change).
  bool SameConditions(const SceneFacts& stored) const;
  // The plain words of the doubt a reply should own up to, or "" when the
  // belief is sure, e.g. "I can't tell for sure whether it's raining, so I'm
  // assuming a wet road". `planned` is the weather the speed was planned for
  // (WorstPlausible's): the clause names its surface ("a snow-covered road").
  std::string DoubtClause(Weather planned = Weather::kUnknown) const;
  // The question to ask the driver when the doubt changes the answer.
  static std::string WeatherQuestion() {
    return "Is it raining? Tell me \"it's raining\" or \"it's dry\" and I'll take it into account.";
  }

  const BeliefParams& params() const { return params_; }

 private:
  struct VisSample {
    double time_s;
    double m;
  };
  void Widen(const std::string& why);
  std::optional<double> Median() const;
  double Error() const { return exact_ ? 1.0 : params_.visibility_error; }
  bool WetPossible() const;
  // A signal that is on (and not given facts, not the driver's word, which
  // override it): the signals then weigh in.
  bool SignalEvidence() const;
  // The signals' likelihood of each weather (all 1 when none is on).
  std::vector<double> SignalLikelihood() const;
  // p_ from the camera's filter and the signals.
  void Recombine();

  BeliefParams params_;
  // One a weather (by WeatherIndex): the camera's filter over its frames,
  // and the belief (the camera's weighed with the car's signals) that every read uses.
  std::vector<double> cam_ = Flat();
  std::vector<double> p_ = Flat();
  // What a belief that has seen nothing holds: the rows' unseen_weight,
  // normalised (clear, rain and fog alike; snow a tenth of one). With a
  // thermometer reading cold enough for it, a weather is as ready as any.
  static std::vector<double> Flat(std::optional<double> outside_temp_c = std::nullopt) {
    std::vector<double> p;
    double sum = 0;
    for (const WeatherRow& r : WeatherTable()) {
      const bool cold = outside_temp_c && *outside_temp_c <= r.max_temp_c;
      p.push_back(cold ? 1.0 : r.unseen_weight);
      sum += p.back();
    }
    for (double& v : p) v /= sum;
    return p;
  }
  CarSignals signals_;
  double p_night_ = 0.5;
  std::deque<VisSample> vis_;
  std::optional<double> last_time_;
  double first_time_ = 0;
  int frames_ = 0;
  int resets_ = 0;
  int surprises_ = 0;  // consecutive frames far outside the interval
  std::string last_reset_;
  std::string road_;
  std::optional<Weather> driver_weather_;
  SceneFacts newest_;
  std::string source_;
  bool exact_ = false;
};

// What a recommendation reply adds about the belief's doubt (the policy
// proposed `given`, planning for WorstPlausible): the doubt clause as a
// sentence, and the weather question when the driver's answer would change
// the speed by 10 mph or more. "" when the belief is sure.
std::string DoubtWords(const SceneBelief& belief, const Telemetry& t,
                       const SpeedPolicyParams& policy = {});

// What the car's own signals made the belief assume, as clauses of the
// doubt (belief_words.cpp); each "" when that signal is off, unknown or
// changed nothing. `planned`: the slippery row the policy plans for (null:
// a dry road).
//   wipers: "your wipers are on, so I'm assuming a wet road" (the planned
//           row's surface: "a snow-covered road" in snow; and "although
//           the camera sees a dry one" when the camera alone reads it dry)
//   fog_lights: "your fog lights are on, so I'm allowing for fog" (only when
//           the camera alone would not have: otherwise it has said so)
struct SignalWords {
  std::string wipers, fog_lights;
};
SignalWords SignalClauses(const BeliefSnapshot& s, const BeliefParams& params,
                          const WeatherRow* planned);

// A driver's statement of the weather ("it's raining", "it is dry", "yes
// it's foggy"), the answer to WeatherQuestion(); nullopt for anything else.
// Deliberately narrow: a plain "yes" stays a confirmation of a proposal.
std::optional<Weather> HeardWeatherFact(const std::string& utterance);

}  // namespace scadas
