#include "scadas/agent/agent.hpp"

#include <spdlog/spdlog.h>

#include <cmath>
#include <cstdio>
#include <ctime>
#include <future>
#include <mutex>

#include "scadas/agent/fleet_words.hpp"
#include "scadas/backends/local/local_modules.hpp"
#include "scadas/core/sentences.hpp"
#include "scadas/memory/scene_memory.hpp"

namespace scadas {
namespace {

// Copies a module's usage into the trace; a fallback becomes a note and a reason.
void Account(const char* module, const ModuleUsage& u, TurnTrace* tr) {
  ModuleTiming& m = tr->modules[module];
  m.calls += u.calls;
  m.tokens_in += u.tokens_in;
  m.tokens_out += u.tokens_out;
  if (u.fallback) {
    tr->fell_back = true;
    m.fallbacks += 1;
    tr->fallbacks.push_back({module, u.fallback->reason});
    tr->notes.push_back(std::string(module) + ": " + u.fallback->detail);
  }
}

// What the driver is told about the model, one short line at most a turn:
// which part was done on board and why, by the module's typed reason. A
// reply the model wrote is not "answered on board" because the refiner fell
// back; a model set aside is not mentioned at all (it was said once).
std::string LineFor(const std::string& module, FallbackReason r) {
  const bool camera = module == "vision";
  const bool reading = module == "refiner" || module == "actuator";
  switch (r) {
    case FallbackReason::kSetAside:
      return "";
    case FallbackReason::kUnreachable:
      return "I can't reach the model right now, so I'm answering on board.";
    case FallbackReason::kNoTools:
      return "The model server can't call functions, so I apply changes on board.";
    case FallbackReason::kNoImages:
      return "The model server takes no images, so I read the camera on board.";
    case FallbackReason::kTooSlow:
      return camera    ? "The model was slow to read the camera, so I read it on board."
             : reading ? "The model was slow, so I worked out the request on board."
                       : "The model was slow to answer, so I'm answering on board.";
    case FallbackReason::kUnusable:
      return camera    ? "The model's view of the camera couldn't be used, so I read it on board."
             : reading ? "The model misread that, so I worked out the request on board."
                       : "The model's answer couldn't be used, so I'm answering on board.";
  }
  return "";
}

constexpr const char* kSetAsideLine =
    "The model isn't answering well, so I'm answering on board for now.";

// The line for this turn's fallbacks so far ("" for none): the set-aside
// news when this turn set the model aside, else an unreachable server, else
// the responder's (the whole reply is on board), else the first module's.
std::string ModelLine(const TurnTrace& tr, const ModelHealth* model) {
  if (model && model->Report().set_aside_this_turn) return kSetAsideLine;
  std::string first, reply;
  for (const TurnTrace::Fallback& f : tr.fallbacks) {
    if (f.reason == FallbackReason::kUnreachable) return LineFor(f.module, f.reason);
    if (f.module == "responder") reply = LineFor(f.module, f.reason);
    if (first.empty()) first = LineFor(f.module, f.reason);
  }
  return reply.empty() ? first : reply;
}

// The reply passed on sentence by sentence (TurnInput::on_sentence): what
// streamed in during the responder, then whatever of the final reply was
// not passed on yet.
class SentenceOut {
 public:
  SentenceOut(const TurnInput& in, const Clock& clock, TurnTrace* tr)
      : sink_(in.on_sentence), tr_(tr), turn_(clock) {}
  bool on() const { return static_cast<bool>(sink_); }
  void Say(const std::string& sentence) {
    if (!sink_) return;
    std::lock_guard<std::mutex> lock(mu_);
    if (!tr_->first_sentence_ms) tr_->first_sentence_ms = turn_.ms();
    said_.push_back(sentence);
    sink_(sentence);
  }
  void ReplyStarts() { reply_start_ = said_.size(); }
  void Streamed() { tr_->streamed_sentences = static_cast<int>(said_.size() - reply_start_); }
  // Passes on the final reply's sentences past those already said (after a
  // fallback the on-board answer follows what was said, it does not repeat it).
  // When nothing streamed (the local backend, --no-stream), nothing is passed
  // on: the turn's whole reply is the one message, as before streaming.
  void Finish(const std::string& response) {
    if (!sink_ || said_.empty()) return;
    // Cut as the streaming responder cuts its reply, so what streamed
    // matches the start of the final reply sentence for sentence.
    std::vector<std::string> all = SplitSentences(response);
    size_t k = 0;
    while (k < all.size() && k < said_.size() && all[k] == said_[k]) ++k;
    for (size_t i = k; i < all.size(); ++i) Say(all[i]);
  }

 private:
  std::function<void(const std::string&)> sink_;
  TurnTrace* tr_;
  Stopwatch turn_;
  std::mutex mu_;
  std::vector<std::string> said_;
  size_t reply_start_ = 0;
};

// A button press as the refiner reads "yes" or "no" with a proposal pending.
// Its words are only the transcript (the page shows them, a model responder
// hears them): nothing parses them back into the decision.
std::optional<RefinedQuery> PressedQuery(ButtonPress b) {
  if (b == ButtonPress::kNone) return std::nullopt;
  const bool confirm = b == ButtonPress::kConfirm;
  RefinedQuery q;
  q.utterance = confirm ? "yes" : "no";
  q.refined = confirm ? "Apply the pending proposal." : "Do not apply the pending proposal.";
  Metadata& m = q.metadata;
  m.intent = confirm ? Intent::kConfirm : Intent::kReject;
  m.sensing_required = m.actuation_required = confirm;
  m.memory_required = true;
  return q;
}

// What a pressed Confirm asks to execute: the pending call itself, which the
// gate and the guard then check like any other.
ActuatorDecision PressedConfirm(const PendingProposal* pending) {
  ActuatorDecision d;
  if (pending)
    d.execute = pending->call;
  else
    d.refusal = "there is nothing waiting for confirmation";
  return d;
}

}  // namespace

Agent::Agent(AgentModules modules, Vehicle* vehicle, SceneAnalyzer* vision, AgentOptions options)
    : modules_(std::move(modules)),
      vehicle_(vehicle),
      vision_(vision),
      options_(options),
      gate_(options.proposal_timeout_s),
      grammar_(MakeLocalRefiner()) {}

Status Agent::CheckHeardDecision(const RefinedQuery& q, const FunctionCall& call) {
  const Status unsure = Status::FailedPrecondition(
      "I'm not sure that was a yes (say yes to apply it, or no to leave it)");
  if (gate_.pending() == nullptr) return Status::Ok();  // the gate refuses it anyway
  RefinerContext ctx;
  ctx.pending_function = gate_.pending()->call.name;
  ctx.metric_units = options_.units == Units::kMetric;
  Result<RefinedQuery> heard = grammar_->Refine(q.utterance, ctx);
  if (!heard.ok()) return unsure;
  const Metadata& m = heard->metadata;
  if (m.intent == Intent::kConfirm) {
    if (call == gate_.pending()->call) return Status::Ok();
    return Status::FailedPrecondition("that is not what I proposed");
  }
  if (m.intent != Intent::kModify || call.name != gate_.pending()->call.name) return unsure;
  const nlohmann::json& a = call.arguments;
  if (std::optional<double> speed = SpeedArgument(call);
      speed && m.slots.speed && std::abs(*speed - *m.slots.speed) <= 0.5) {
    return Status::Ok();
  }
  if (call.Is(AdasFunction::kSetFollowingDistance) && m.slots.gap && a.contains("gap") &&
      a["gap"].is_number() && a["gap"].get<double>() == *m.slots.gap) {
    return Status::Ok();
  }
  return Status::FailedPrecondition("that is not the value you asked for");
}

std::optional<RememberedView> Agent::RememberView(const Telemetry& t, TurnTrace* tr) {
  if (options_.memory == nullptr || !options_.reuse_remembered_views || !frame_)
    return std::nullopt;
  if (!t.valid || t.edge.empty()) return std::nullopt;  // no map anchor: no "here"
  Stopwatch sw(*options_.clock);
  Result<std::optional<RememberedView>> v = options_.memory->RecallSameView(t, *frame_);
  tr->modules["memory"].ms += sw.ms();
  if (!v.ok()) {
    tr->notes.push_back("memory: " + v.status().message());
    return std::nullopt;
  }
  return std::move(*v);
}

std::vector<CameraFrame> Agent::FramesToRead(const TurnInput& in, const Telemetry& t) const {
  std::vector<CameraFrame> out;
  if (in.scene || !frame_) return out;
  if (!in.frame) {
    std::vector<CameraFrame> recent = vehicle_->RecentFrames();
    if (!recent.empty()) {
      // Only frames not fused yet: none new means the belief is up to date.
      for (CameraFrame& f : recent) {
        if (f.time_s > fused_until_s_) out.push_back(std::move(f));
      }
      const size_t keep = static_cast<size_t>(std::max(1, options_.belief_frames));
      if (out.size() > keep) out.erase(out.begin(), out.end() - static_cast<long>(keep));
      return out;
    }
  }
  out.push_back({t.time_s, t.edge, *frame_});  // no history: the turn's one frame
  return out;
}

std::vector<Agent::FrameReading> Agent::ReadFrames(std::vector<CameraFrame> frames) {
  std::vector<FrameReading> out;
  for (CameraFrame& f : frames) {
    FrameReading r;
    r.analysis = vision_->Analyze(f.jpeg);
    // The model may still read it after the turn has moved on (FuseLateReadings).
    if (r.analysis.ok() && r.analysis->usage.fallback &&
        r.analysis->usage.fallback->reason == FallbackReason::kTooSlow) {
      if (late_frames_.size() >= kLateFramesKept) late_frames_.erase(late_frames_.begin());
      late_frames_.push_back(f);
    }
    r.frame = std::move(f);
    out.push_back(std::move(r));
  }
  return out;
}

bool Agent::Fuse(std::vector<FrameReading> readings, TurnTrace* tr) {
  bool any = false;
  for (FrameReading& r : readings) {
    if (!r.analysis.ok()) {
      tr->notes.push_back("vision: " + r.analysis.status().message());
      continue;
    }
    Account("vision", r.analysis->usage, tr);
    belief_.Observe(FrameEvidence::From(*r.analysis, r.frame.time_s, r.frame.edge));
    fused_until_s_ = std::max(fused_until_s_, r.frame.time_s);
    any = true;
  }
  return any;
}

void Agent::ReadScene(const TurnInput& in, const Telemetry& t, const Metadata& m,
                      EarlyVision* early, TurnTrace* tr) {
  if (in.scene) {
    // Facts given directly are the truth of one moment: the belief rests on them alone.
    belief_.Reset("the scene was given");
    belief_.Observe(FrameEvidence::FromFacts(*in.scene, t.time_s, t.edge, 1.0, "replay"));
    scene_ = *in.scene;
    scene_description_ = Describe(scene_);
    scene_source_ = "replay";
    tr->scene_read = true;
    return;
  }
  if (!m.vision_required || !frame_) return;
  if (!early->future.valid() && !early->remembered) early->remembered = RememberView(t, tr);
  if (early->remembered) {
    // The camera shows what it showed last time here: those facts, no vision
    // call. The stored view is one reading of the belief.
    const RememberedView& v = *early->remembered;
    if (in.frame) belief_.Reset("one frame was given");
    belief_.Observe(FrameEvidence::FromFacts(v.facts, t.time_s, t.edge, 0.9, "memory"));
    scene_ = belief_.MostLikely();
    scene_description_ = Describe(scene_);
    scene_source_ = "memory";
    tr->scene_read = true;
    tr->notes.push_back("scene from memory: the view matches the scene stored here at " + v.when +
                        "; vision skipped");
    return;
  }
  if (vision_ == nullptr) {
    tr->notes.push_back("a camera frame was given but no scene analyser is configured");
    return;
  }
  Stopwatch sw(*options_.clock);
  std::vector<FrameReading> readings;
  if (early->future.valid()) {
    readings = early->future.get();  // started beside the refiner
    tr->modules["vision"].ms = early->ms;
  } else {
    readings = ReadFrames(to_read_);
    tr->modules["vision"].ms = sw.ms();
  }
  // A frame given with the turn (replay, --frame) is the whole belief.
  if (in.frame) belief_.Reset("one frame was given");
  Fuse(std::move(readings), tr);
  if (belief_.empty()) return;
  scene_ = belief_.MostLikely();
  scene_description_ = Describe(scene_);
  scene_source_ = "vision";
  tr->scene_read = true;
}

void Agent::FuseLateReadings(TurnTrace* tr) {
  if (vision_ == nullptr) return;
  for (SceneAnalyzer::LateReading& late : vision_->TakeLateReadings()) {
    for (const CameraFrame& f : late_frames_) {
      if (f.jpeg != late.image) continue;
      belief_.Observe(FrameEvidence::From(late.analysis, f.time_s, f.edge));
      tr->notes.push_back("vision: the model's late reading of the frame at " +
                          std::to_string(f.time_s) + " s fed the belief");
      break;
    }
  }
}

std::string Agent::TakeModelLine(const TurnTrace& tr) {
  std::string line = ModelLine(tr, modules_.model.get());
  if (line.empty() && set_aside_owed_) line = kSetAsideLine;
  if (line == kSetAsideLine) set_aside_owed_ = false;
  return line;
}

void Agent::EndModelTurn(const std::string& said, TurnTrace* tr) {
  if (!modules_.model) return;
  modules_.model->EndTurn();
  tr->model = modules_.model->Report();
  // A turn whose one line went on something else tells it next turn.
  if (tr->model->set_aside_this_turn && said != kSetAsideLine) set_aside_owed_ = true;
  if (tr->model->taken_back_this_turn)
    tr->notes.push_back("model: it answered a background probe well and is in use again");
  if (tr->model->standing == ModelStanding::kSetAside)
    tr->notes.push_back("model: set aside (" + tr->model->last_trouble + ")");
}

void Agent::TakeWeatherFact(Weather w, const Telemetry& t, TurnTrace* tr) {
  belief_.TellWeather(w, t.time_s);
  tr->notes.push_back(std::string("the driver said the weather is ") + std::string(ToString(w)));
  if (options_.memory == nullptr) return;
  // Stored as a scene of this place and time whose weather is the driver's word.
  SceneFacts f = belief_.MostLikely();
  f.weather = w;
  SceneObservation o;
  o.telemetry = t;
  o.facts = f;
  o.description = "the driver said: " + std::string(ToString(w));
  if (Result<long long> id = options_.memory->RecordScene(o); !id.ok())
    NoteUnsaved(id.status(), tr);
}

ActuationOutcome Agent::Actuate(const RefinedQuery& q, bool pressed, const Telemetry& t,
                                TurnTrace* tr) {
  ActuationOutcome out;
  Stopwatch sw(*options_.clock);
  Result<ActuatorDecision> d =
      pressed ? PressedConfirm(gate_.pending()) : modules_.actuator->Decide(q, gate_.pending(), t);
  if (!pressed) tr->modules["actuator"].ms = sw.ms();
  if (d.ok()) Account("actuator", d->usage, tr);
  if (!d.ok()) {
    out.refusal = "the actuator failed: " + d.status().message();
    tr->notes.push_back(*out.refusal);
    return out;
  }
  if (d->execute) {
    if (Status s = pressed ? Status::Ok() : CheckHeardDecision(q, *d->execute); !s.ok()) {
      out.refusal = s.message();
      tr->notes.push_back("refused " + d->execute->name + ": " + s.message());
      return out;
    }
    // The gate, not the actuator, decides whether anything may run.
    Result<PendingProposal> taken = gate_.Take(t.time_s, scene_);
    if (!taken.ok()) {
      out.refusal = taken.status().message();
      return out;
    }
    const FunctionCall& call = *d->execute;
    bool same_function = call.name == taken->call.name;
    bool unchanged = call == taken->call;
    if (!same_function || (q.metadata.intent == Intent::kConfirm && !unchanged)) {
      out.refusal = "that is not what I proposed";
      tr->notes.push_back("refused " + call.name + ": it does not match the pending proposal");
      gate_.Offer(std::move(*taken));
      return out;
    }
    if (Status s = ValidateInScene(call, t, scene_); !s.ok()) {
      out.refusal = s.message();
      tr->notes.push_back("refused " + call.name + ": " + s.message());
      gate_.Offer(std::move(*taken));  // the original proposal still stands
      return out;
    }
    out.command = vehicle_->Apply(call);
    RecordDecision(*taken, q.metadata.intent, call, tr);
    if (options_.memory != nullptr) {
      if (Status s = options_.memory->RecordCommand(taken->memory_id, *out.command); !s.ok()) {
        NoteUnsaved(s, tr);
      }
    }
    return out;
  }
  if (d->propose) {
    if (Status s = ValidateInScene(*d->propose, t, scene_); !s.ok()) {
      out.refusal = s.message();
      tr->notes.push_back("refused proposal " + d->propose->name + ": " + s.message());
      return out;
    }
    out.proposed = d->propose;
    return out;
  }
  out.refusal = d->refusal;
  return out;
}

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

// Adds `sentence` to a reply before its closing question, so the driver
// hears why, then is asked.
void SayBeforeTheQuestion(const std::string& sentence, std::string* reply) {
  if (sentence.empty()) return;
  const size_t ask = reply->rfind(" Would you like");
  if (ask == std::string::npos)
    *reply += " " + sentence;
  else
    reply->insert(ask, " " + sentence);
}

}  // namespace

void Agent::Recall(const RefinedQuery& q, const Telemetry& t, TurnContext* ctx, TurnTrace* tr) {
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

std::optional<long long> Agent::RecordRecommendation(const Telemetry& t, const Response& r,
                                                     TurnTrace* tr) {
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

TurnTrace Agent::RunTurn(const TurnInput& in) {
  // The driver has finished speaking: the turn's deadline runs from now.
  if (modules_.model) modules_.model->BeginTurn();
  TurnTrace tr;
  SentenceOut out(in, *options_.clock, &tr);
  tr.turn = ++turn_;
  unsaved_.reset();
  const std::optional<RefinedQuery> pressed = PressedQuery(in.button);
  const std::string& words = pressed ? pressed->utterance : in.utterance;
  tr.utterance = words;
  tr.backend = modules_.backend;

  Result<Telemetry> telemetry = vehicle_->ReadTelemetry();
  Telemetry t;
  if (telemetry.ok()) {
    t = *telemetry;
  } else {
    t.valid = false;
    tr.notes.push_back("telemetry: " + telemetry.status().message());
  }

  // The frame this turn looks at; facts given directly need none.
  frame_.reset();
  if (!in.scene) frame_ = in.frame ? in.frame : vehicle_->LatestFrameJpeg();
  FuseLateReadings(&tr);
  // When the words already say the camera is needed, the scene is read
  // beside refinement (the paper ran them one after the other): from memory
  // when this place looked like this before, else by vision.
  to_read_ = FramesToRead(in, t);
  EarlyVision early;
  if (frame_ && LooksSceneRelated(words)) {
    early.remembered = RememberView(t, &tr);
    if (!early.remembered && vision_ != nullptr) {
      early.future = std::async(std::launch::async, [this, &early, frames = to_read_] {
        Stopwatch vsw(*options_.clock);
        std::vector<FrameReading> r = ReadFrames(frames);
        early.ms = vsw.ms();
        return r;
      });
    }
  }
  // "It's raining": the driver's answer to the belief's question is a fact
  // here and now, and the turn is the recommendation again with it.
  std::string utterance = words;
  const std::optional<Weather> said = HeardWeatherFact(words);
  if (said) {
    TakeWeatherFact(*said, t, &tr);
    utterance = "could you recommend a safe speed for this road";
  }

  RefinerContext rctx;
  if (gate_.pending()) rctx.pending_function = gate_.pending()->call.name;
  rctx.metric_units = options_.units == Units::kMetric;
  Stopwatch sw(*options_.clock);
  Result<RefinedQuery> refined =
      pressed ? Result<RefinedQuery>(*pressed) : modules_.refiner->Refine(utterance, rctx);
  if (!pressed) tr.modules["refiner"].ms = sw.ms();
  RefinedQuery q;
  if (refined.ok()) {
    q = std::move(*refined);
    if (!pressed) Account("refiner", q.usage, &tr);
  } else {
    q.utterance = words;
    q.metadata.clarification = "Sorry, I couldn't process that: " + refined.status().message();
    tr.notes.push_back("refiner: " + refined.status().message());
  }
  tr.refined = q.refined;
  tr.metadata = q.metadata;
  tr.service = ServiceType(q.metadata);

  // The car's own signals (wipers, lights) as they are now: the belief weighs
  // them on the camera's reading whenever a turn reads it.
  belief_.ObserveSignals(t.signals);
  ReadScene(in, t, q.metadata, &early, &tr);
  if (early.future.valid()) early.future.wait();  // started for nothing: the refiner said no

  TurnContext ctx;
  ctx.memory_enabled = options_.memory != nullptr;
  ctx.telemetry = t;
  ctx.scene = scene_;
  // A speed is planned for the worst plausible reading of the belief.
  const bool recommending = q.metadata.intent == Intent::kRecommendSpeed;
  if (recommending && !belief_.empty()) ctx.scene = belief_.WorstPlausible(t);
  ctx.scene_description = scene_description_;
  if (gate_.pending()) ctx.pending = *gate_.pending();
  ctx.last_proposal = last_proposal_;
  ctx.units = options_.units;
  Recall(q, t, &ctx, &tr);
  if (q.metadata.actuation_required) {
    if (!t.valid) {
      ctx.actuation.refusal = "I can't reach the car right now";
    } else {
      ctx.actuation = Actuate(q, pressed.has_value(), t, &tr);
    }
  }
  if (q.metadata.intent == Intent::kReject) {
    std::optional<PendingProposal> withdrawn = gate_.Withdraw();
    if (withdrawn) RecordDecision(*withdrawn, Intent::kReject, std::nullopt, &tr);
  }

  // The one line about the model this turn: said before the reply when the
  // modules before the responder already called for it.
  std::string model_line;
  if (out.on()) {
    model_line = TakeModelLine(tr);
    for (const std::string& s : SplitSentences(model_line)) out.Say(s);
    out.ReplyStarts();
    ctx.say = [&out](const std::string& s) { out.Say(s); };
  }
  sw.Restart();
  Result<Response> response = modules_.responder->Respond(q, ctx);
  out.Streamed();
  tr.modules["responder"].ms = sw.ms();
  if (!response.ok()) {
    tr.response = "Sorry, I couldn't put an answer together: " + response.status().message();
    tr.notes.push_back("responder: " + response.status().message());
  } else {
    Account("responder", response->usage, &tr);
    tr.response = response->text;
    if (said) {
      tr.response = "Thanks, I'll take it that it's " +
                    std::string(*said == Weather::kRain  ? "raining"
                                : *said == Weather::kFog ? "foggy"
                                                         : "dry") +
                    " here. " + tr.response;
    }
    // Owning up to doubt, unless the driver's own choice for this place was kept.
    const bool own_choice = response->recommendation &&
                            response->recommendation->limiter == SpeedLimiter::kDriverPreference;
    if (recommending && response->recommendation && !own_choice) {
      if (!belief_.empty()) SayBeforeTheQuestion(DoubtWords(belief_, t), &tr.response);
      SayBeforeTheQuestion(FleetSentence(t, ctx, *response->recommendation, &tr), &tr.response);
    }
    std::optional<long long> memory_id;
    if (q.metadata.intent == Intent::kRecommendSpeed)
      memory_id = RecordRecommendation(t, *response, &tr);
    if (response->proposal) {
      // The guard sees every proposal, whichever backend wrote it.
      if (Status s = ValidateInScene(*response->proposal, t, scene_); s.ok()) {
        PendingProposal p{*response->proposal, t.time_s, scene_, t, response->reason, memory_id};
        last_proposal_ = p;
        gate_.Offer(std::move(p));
        tr.proposal = response->proposal;
      } else {
        tr.notes.push_back("dropped proposal: " + s.message());
      }
    }
  }
  if (model_line.empty()) model_line = TakeModelLine(tr);
  if (!model_line.empty()) tr.response = model_line + " " + tr.response;
  EndModelTurn(model_line, &tr);
  // Said, not only noted: the page and the chat show no notes, and a driver
  // who thinks a choice was remembered expects it offered here next time.
  if (unsaved_) tr.response += " I couldn't save this in my memory: " + *unsaved_ + ".";
  out.Finish(tr.response);
  tr.command = ctx.actuation.command;
  tr.telemetry = t;
  if (!scene_.Empty()) tr.scene = scene_;
  tr.scene_description = scene_.Empty() ? "" : scene_description_;
  tr.scene_source = scene_source_;
  if (!belief_.empty()) {
    tr.belief = belief_.Snapshot();
    if (recommending) tr.planned_scene = ctx.scene;
  }
  if (tr.command) {
    spdlog::info("turn {}: {} -> {}", tr.turn, tr.command->call.name,
                 tr.command->ok ? "ok" : tr.command->error);
  }
  vehicle_->AdvanceBetweenTurns();
  return tr;
}

}  // namespace scadas
