// Section 2, second half: laps of each scenario's loop in fog, rendered and
// read by the vision module, the same question at the same four places on
// every lap, the driver accepting each proposal.
//
// The fog stands where it is: a place keeps the density it had on the first
// lap, thinning or thickening a little from pass to pass (kFogWander), as one
// fog bank does over a drive. The synthetic frames alone draw a new fog
// (40-150 m) on every frame; laps over those are not visits in the same
// conditions, so the revisit rule rightly recomputes there and the spreads
// measure the fog's change, not inconsistency. That run is kept as a
// contrast line (policy on the true facts alone spreads as much).
#include <algorithm>
#include <cmath>

#include "revisits.hpp"
#include "scadas/agent/agent.hpp"
#include "scadas/backends/local/local_modules.hpp"
#include "scadas/core/speed_policy.hpp"
#include "scadas/core/vehicle.hpp"
#include "scadas/memory/scene_memory.hpp"
#include "scadas/sim/camera_renderer.hpp"
#include "scadas/sim/virtual_vehicle.hpp"
#include "scadas/vision/local_scene_analyzer.hpp"
#include "session_runner.hpp"

namespace scadas::eval {
namespace {

constexpr int kFramesPerLap = 24;  // SyntheticScenarioFrame's loop
constexpr int kPlaces[] = {2, 8, 14, 20};
// Fog density on lap i relative to the first lap: visibility within 0.89..1.14
// of it, inside the factor the revisit rule calls the same conditions
// (kSameVisibilityFactor 1.5) with room for the vision estimate's own error.
constexpr double kFogWander[] = {1.0, 0.88, 1.12, 0.94, 1.06, 0.9, 1.1, 0.97};

struct LapVisits {
  PlaceVisits on, off, truth;  // proposed mph; policy on true facts
  std::map<PlaceKey, std::vector<double>> true_vis_m, seen_vis_m;  // memory-off run
};

Result<RenderedFrame> LapFrame(const std::string& scenario, int lap, int place, bool standing_fog,
                               Telemetry* ego) {
  Result<SyntheticFrame> f =
      SyntheticScenarioFrame(scenario, Weather::kFog, false, lap * kFramesPerLap + place);
  if (!f.ok()) return f.status();
  if (standing_fog) {
    Result<SyntheticFrame> first = SyntheticScenarioFrame(scenario, Weather::kFog, false, place);
    if (!first.ok()) return first.status();
    f->view.fog_beta = first->view.fog_beta * kFogWander[lap % std::size(kFogWander)];
  }
  *ego = f->ego;
  return RenderCameraFrame(f->view);
}

Result<LapVisits> DriveLaps(Ctx& c, const std::string& scenario, int laps, bool standing_fog) {
  LapVisits out;
  for (bool with_memory : {true, false}) {
    std::unique_ptr<SceneMemory> memory;
    if (with_memory) {
      Result<std::unique_ptr<SceneMemory>> m =
          FreshSessionMemory(c.scratch.path, scenario + (standing_fog ? "-laps" : "-laps-redrawn"));
      if (!m.ok()) return m.status();
      memory = std::move(*m);
    }
    std::unique_ptr<SceneAnalyzer> vision = MakeLocalSceneAnalyzer();
    AgentOptions ao;
    ao.memory = memory.get();
    VirtualVehicle vehicle(Telemetry{});
    Agent agent(MakeLocalModules(), &vehicle, vision.get(), ao);
    for (int lap = 0; lap < laps; ++lap) {
      for (int place : kPlaces) {
        Telemetry ego;
        Result<RenderedFrame> frame = LapFrame(scenario, lap, place, standing_fog, &ego);
        if (!frame.ok()) return frame.status();
        nlohmann::json tel = ego;
        // The car arrives with the cruise control off: with the set speed the
        // last place left, a recommendation equal to it is "already fits" and
        // no proposal, and that visit would drop out of the spread.
        tel["set_speed_mph"] = nullptr;
        (void)vehicle.Override(tel);
        TurnTrace t = agent.RunTurn(
            {"could you recommend a safe speed for this road", std::nullopt, frame->jpeg});
        AddRecommendation(t, with_memory ? &out.on : &out.off);
        if (!with_memory && t.proposal) {
          PlaceKey key{PlaceOf(t.telemetry),
                       t.scene ? std::string(ToString(t.scene->weather)) : "unknown"};
          out.truth[key].push_back(RecommendSpeed(frame->facts, ego).speed_mph);
          out.true_vis_m[key].push_back(frame->facts.visibility_m.value_or(0));
          out.seen_vis_m[key].push_back(t.scene ? t.scene->visibility_m.value_or(0) : 0);
        }
        // The driver accepts every proposal.
        if (t.proposal) agent.RunTurn({"yes", std::nullopt, std::nullopt});
      }
    }
  }
  return out;
}

std::string Range(const std::vector<double>& v) {
  if (v.empty()) return "-";
  auto [lo, hi] = std::minmax_element(v.begin(), v.end());
  return Fixed(*lo, 0) + "-" + Fixed(*hi, 0);
}

}  // namespace

void LapRevisits(Ctx& c, std::ofstream& csv, WorstSpreads* worst) {
  const int laps = c.o.quick ? 3 : 4;
  c.md << "### Laps of each scenario in fog, through vision\n\n"
       << laps << " laps of each scenario's loop, the same question at the same four places on "
       << "every lap, from frames rendered there and read by the local vision module; the "
          "driver accepts each proposal. The fog stands where it is: each place keeps its "
          "first-lap density and thins or thickens by up to 12 % from lap to lap (traffic "
          "changes freely). \"True fog\" is the renderer's visibility, \"seen\" the vision "
          "module's estimate, \"policy on truth\" the speed policy fed the renderer's own "
          "facts (what perfect vision would propose).\n\n"
       << "| laps | place | visits | true fog (m) | seen (m) | policy on truth (mph) | memory on "
          "(mph) | spread on | memory off (mph) | spread off |\n"
       << "|---|---|---|---|---|---|---|---|---|---|\n";
  std::string contrast, why;
  for (const std::string& scenario : c.o.scenarios) {
    Result<LapVisits> standing = DriveLaps(c, scenario, laps, true);
    Result<LapVisits> redrawn = standing.ok() ? DriveLaps(c, scenario, laps, false) : standing;
    c.progress->Step("revisits: " + scenario + " laps");
    if (!redrawn.ok()) {
      c.Note(scenario + " laps: " + redrawn.status().message());
      continue;
    }
    for (const auto& [key, v_off] : standing->off) {
      const std::vector<double>& v_on = standing->on[key];
      double s_on = Spread(v_on), s_off = Spread(v_off);
      worst->Add("local backend, laps through vision (standing fog)", s_on, s_off);
      if (s_on > 0) {
        // Why memory did not hold it: the rule's two tests, from the data.
        const std::vector<double>& seen = standing->seen_vis_m[key];
        auto [lo, hi] = std::minmax_element(seen.begin(), seen.end());
        bool vision = *lo > 0 && *hi / *lo > kSameVisibilityFactor;
        why += "- " + scenario + " " + key.first + ": " +
               (vision ? "the vision estimates there range " + Range(seen) +
                             " m, more than the factor " + Fixed(kSameVisibilityFactor, 1) +
                             " the revisit rule calls the same conditions (true fog " +
                             Range(standing->true_vis_m[key]) +
                             " m): vision misread the fog on one of the passes."
                       : std::string("the estimates stay within the factor ") +
                             Fixed(kSameVisibilityFactor, 1) +
                             ", so the frames fell below the similarity bar.") +
               "\n";
      }
      worst->Add("policy on the true facts (no memory either way), laps",
                 Spread(standing->truth[key]), Spread(standing->truth[key]));
      c.md << "| " << scenario << " | " << key.first << " | " << v_off.size() << " | "
           << Range(standing->true_vis_m[key]) << " | " << Range(standing->seen_vis_m[key]) << " | "
           << ListMph(standing->truth[key]) << " | " << ListMph(v_on) << " | " << Fixed(s_on, 0)
           << " | " << ListMph(v_off) << " | " << Fixed(s_off, 0) << " |\n";
      for (bool m : {true, false}) {
        const std::vector<double>& v = m ? v_on : v_off;
        for (size_t i = 0; i < v.size(); ++i) {
          csv << scenario << "-laps,local," << key.first << "," << key.second << ","
              << (m ? "on" : "off") << "," << i + 1 << "," << v[i] << ",";
          if (!m && i < standing->true_vis_m[key].size()) {
            csv << Fixed(standing->true_vis_m[key][i], 1) << ","
                << Fixed(standing->seen_vis_m[key][i], 1);
          } else {
            csv << ",";
          }
          csv << "\n";
        }
      }
    }
    double r_on = 0, r_off = 0, r_truth = 0;
    for (const auto& [key, v] : redrawn->off) {
      r_on = std::max(r_on, Spread(redrawn->on[key]));
      r_off = std::max(r_off, Spread(v));
      r_truth = std::max(r_truth, Spread(redrawn->truth[key]));
    }
    contrast += "- " + scenario + ": " + Fixed(r_on, 0) + " mph with memory, " + Fixed(r_off, 0) +
                " without; the policy on the true facts alone: " + Fixed(r_truth, 0) + " mph.\n";
  }
  c.md << "\nWith memory off the spread is the vision estimate's wander plus the fog's own "
          "(compare the policy-on-truth column); with memory on, a return in the same "
          "conditions proposes what the driver accepted there before. "
       << (why.empty() ? std::string("Every place kept one answer with memory.\n\n")
                       : "Where the spread with memory is not 0:\n\n" + why + "\n")
       << "Contrast: the same laps with the fog drawn anew on every frame (40-150 m at one "
          "place, what the synthetic frames do and what this report used before); those are "
          "not revisits in the same conditions, so the revisit rule recomputes and the "
          "spread follows the fog:\n\n"
       << contrast << "\n";
}

}  // namespace scadas::eval
