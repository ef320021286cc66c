// The agent's memory stages: what is recalled for a turn (the revisit rule,
// the driver's past decisions, the fleet's summary) and what a turn stores.
#include <cmath>
#include <cstdio>
#include <ctime>

#include "scadas/agent/agent.hpp"
#include "scadas/agent/fleet_words.hpp"
#include "scadas/memory/scene_memory.hpp"
#include "turn_notes.hpp"

namespace scadas {
namespace {

SceneObservation Observation(const std::optional<std::string>& frame, const Telemetry& t,
                             const SceneFacts& scene, const std::string& description) {
  SceneObservation o;
  o.telemetry = t;
  o.facts = scene;
  o.description = description;
  o.frame = frame;
  return o;
}

// Seconds from an ISO-8601 UTC time ("2026-12-14T23:07:24.123Z") to
// `now_s` (Unix seconds), or nullopt when it does not parse.
std::optional<double> SecondsSince(const std::string& iso, double now_s) {
  std::tm tm{};
  double sec = 0;
  if (std::sscanf(iso.c_str(), "%d-%d-%dT%d:%d:%lf", &tm.tm_year, &tm.tm_mon, &tm.tm_mday,
                  &tm.tm_hour, &tm.tm_min, &sec) != 6) {
    return std::nullopt;
  }
  tm.tm_year -= 1900;
  tm.tm_mon -= 1;
  double then = static_cast<double>(timegm(&tm)) + sec;
  return now_s - then;
}

// Where and when a recalled scene was, seen from this turn: along this road
// when it is on the same edge, and how long before `now_s` (Unix seconds).
void Locate(const Telemetry& t, double now_s, MemoryHit* h) {
  if (!t.edge.empty() && h->edge == t.edge) h->road_offset_m = h->pos_m - t.pos_m;
  h->age_s = SecondsSince(h->when, now_s);
}

}  // namespace

void Agent::RecallScenes(const RefinedQuery& q, const Telemetry& t, TurnContext* ctx,
                         TurnTrace* tr) {
  const Metadata& m = q.metadata;
  if (options_.memory == nullptr) return;
  if (m.intent != Intent::kRecommendSpeed && m.intent != Intent::kAuditHistory) return;
  Stopwatch sw(*options_.clock);
  if (m.intent == Intent::kAuditHistory && !m.slots.here) {
    // "What do I usually set in fog": the driver's decisions anywhere.
    AuditFilter f;
    f.weather = m.slots.weather;
    f.decided_only = true;
    f.limit = 50;
    if (!AddDecisions(f, t, ctx, tr)) return;
  } else {
    Result<std::vector<MemoryHit>> hits =
        options_.memory->Recall(Observation(frame_, t, scene_, scene_description_), 10);
    if (!hits.ok()) {
      tr->notes.push_back("memory: " + hits.status().message());
      return;
    }
    ctx->memory = std::move(*hits);
    // Read by the camera, "the same conditions" is the belief's call: with
    // the estimator's error and hysteresis, not two point estimates (and
    // then the embedding's similarity, which moves with those estimates,
    // is not asked as well).
    const bool judged = !belief_.empty() && scene_source_ != "replay";
    if (judged) {
      for (MemoryHit& h : ctx->memory) {
        if (h.same_place) h.same_conditions = belief_.SameConditions(h.facts);
      }
    }
    // The revisit rule: the newest decision at this place in these conditions.
    for (const MemoryHit& h : ctx->memory) {
      if (!h.same_place || !h.same_conditions || h.decision.empty()) continue;
      if (!judged && h.similarity < kRevisitMinSimilarity) continue;
      if (!ctx->revisit || h.scene_id > ctx->revisit->scene_id) ctx->revisit = h;
    }
    if (m.intent == Intent::kAuditHistory) {
      // "What did I pick here": a driver means around here on this road and
      // lately, not within the revisit rule's 25 m. This road's decisions and
      // the newest anywhere join the recalled scenes for the answer.
      AuditFilter f;
      f.weather = m.slots.weather;
      f.decided_only = true;
      f.limit = 20;
      if (!t.edge.empty()) {
        AuditFilter road = f;
        road.edge = t.edge;
        road.limit = 50;
        AddDecisions(road, t, ctx, tr);  // a failure is a note; the recalled scenes stand
      }
      AddDecisions(f, t, ctx, tr);
    }
  }
  const double now_s = options_.clock->WallSeconds();
  for (MemoryHit& h : ctx->memory) Locate(t, now_s, &h);
  tr->memory = ctx->memory;
  tr->modules["memory"].ms += sw.ms();
}

bool Agent::AddDecisions(const AuditFilter& f, const Telemetry& t, TurnContext* ctx,
                         TurnTrace* tr) {
  Result<std::vector<AuditEntry>> rows = options_.memory->Audit(f);
  if (!rows.ok()) {
    tr->notes.push_back("memory: " + rows.status().message());
    return false;
  }
  for (const AuditEntry& e : *rows) {
    bool known = false;
    for (const MemoryHit& h : ctx->memory) known |= h.scene_id == e.scene_id;
    if (known) continue;
    MemoryHit h;
    h.scene_id = e.scene_id;
    h.when = e.when;
    h.facts = e.facts;
    h.decision = e.decision;
    h.confirmed_speed_mph = e.final_mph;
    h.recommended_speed_mph = e.recommended_mph;
    h.edge = e.edge;
    h.pos_m = e.pos_m;
    h.same_place =
        !t.edge.empty() && e.edge == t.edge && std::abs(e.pos_m - t.pos_m) <= kSamePlaceRadiusM;
    h.same_conditions = SameConditions(e.facts, scene_);
    ctx->memory.push_back(std::move(h));
  }
  return true;
}

std::string Agent::FleetSentence(const Telemetry& t, const TurnContext& ctx,
                                 const SpeedRecommendation& policy, TurnTrace* tr) {
  if (options_.memory == nullptr || t.edge.empty()) return "";
  // The driver's own history here comes first: the fleet speaks only where
  // this driver has never decided.
  for (const MemoryHit& h : ctx.memory) {
    if (h.same_place && !h.decision.empty()) return "";
  }
  Result<std::optional<FleetPlaceSummary>> fleet = options_.memory->FleetSummaryAt(t, ctx.scene);
  if (!fleet.ok()) {
    tr->notes.push_back("fleet: " + fleet.status().message());
    return "";
  }
  if (!*fleet) return "";
  std::string words = FleetWords(**fleet, ctx.scene, policy, kFleetMinDrivers);
  tr->notes.push_back("fleet: " + std::to_string((*fleet)->drivers) + " drivers here, median " +
                      std::to_string(static_cast<int>(std::round((*fleet)->median_mph))) + " mph" +
                      (words.empty() ? " (not said)" : ""));
  return words;
}

std::optional<long long> Agent::Remember(const RefinedQuery& q, const Telemetry& t,
                                         const Response& r, TurnTrace* tr) {
  if (q.metadata.intent != Intent::kRecommendSpeed) return std::nullopt;
  if (options_.memory == nullptr) return std::nullopt;
  Result<long long> scene =
      options_.memory->RecordScene(Observation(frame_, t, scene_, scene_description_));
  if (!scene.ok()) {
    NoteUnsaved(scene.status(), tr);
    return std::nullopt;
  }
  // What was recommended is what was proposed, when a speed was: a model's
  // proposal (the revisit rule's value, say) can differ from the policy's
  // ceiling it carries, and the next revisit is capped at what is stored here.
  std::optional<double> speed;
  if (r.recommendation) speed = r.recommendation->speed_mph;
  if (std::optional<double> proposed = r.proposal ? SpeedArgument(*r.proposal) : std::nullopt) {
    speed = proposed;
  }
  Result<long long> id = options_.memory->RecordRecommendation(*scene, r.proposal, speed, r.reason);
  if (!id.ok()) {
    NoteUnsaved(id.status(), tr);
    return std::nullopt;
  }
  return *id;
}

void Agent::RecordDecision(const PendingProposal& p, Intent intent,
                           const std::optional<FunctionCall>& final_call, TurnTrace* tr) {
  if (options_.memory == nullptr || !p.memory_id) return;
  DriverDecision d = intent == Intent::kReject   ? DriverDecision::kRejected
                     : intent == Intent::kModify ? DriverDecision::kModified
                                                 : DriverDecision::kAccepted;
  std::optional<double> final_mph;
  if (final_call && final_call->arguments.contains("speed"))
    final_mph = final_call->arguments["speed"].get<double>();
  if (Status s = options_.memory->RecordDecision(*p.memory_id, d, final_mph); !s.ok()) {
    NoteUnsaved(s, tr);
  }
}

void Agent::NoteUnsaved(const Status& s, TurnTrace* tr) {
  tr->notes.push_back("memory: " + s.message());
  if (!unsaved_) unsaved_ = s.message();
}

}  // namespace scadas
