#include "scadas/agent/agent.hpp"

#include <spdlog/spdlog.h>

#include "scadas/backends/local/local_modules.hpp"
#include "scadas/core/road_conditions.hpp"
#include "scadas/core/sentences.hpp"
#include "sentence_out.hpp"
#include "turn_notes.hpp"

namespace scadas {
namespace {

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

// Adds `sentence` to a reply before its closing question (a recommendation
// ends with one, kApplyQuestion or the model's own wording), so the driver
// hears why, then is asked. A reply that ends otherwise gets it at the end.
void SayBeforeTheQuestion(const std::string& sentence, std::string* reply) {
  if (sentence.empty()) return;
  size_t ask = std::string::npos;
  if (!reply->empty() && reply->back() == '?') {
    // The question starts after the last sentence end (". ", "! ", "? ") before it.
    for (size_t i = reply->size() - 1; i-- > 1;) {
      if ((*reply)[i] == ' ' &&
          std::string_view(".!?").find((*reply)[i - 1]) != std::string::npos) {
        ask = i;
        break;
      }
    }
  }
  if (ask == std::string::npos)
    *reply += " " + sentence;
  else
    reply->insert(ask, " " + sentence);
}

// What the turn asks the refiner when the driver has just told the weather:
// the recommendation again, with that fact.
constexpr const char* kRecommendAgain = "could you recommend a safe speed for this road";

}  // namespace

Agent::Agent(AgentModules modules, Vehicle* vehicle, SceneAnalyzer* vision, AgentOptions options)
    : modules_(std::move(modules)),
      vehicle_(vehicle),
      vision_(vision),
      options_(options),
      gate_(options.proposal_timeout_s),
      grammar_(MakeLocalRefiner()) {}

// The turn, as its stages: perceive (the car, and the camera beside
// refinement), refine, recall, gate and actuate, respond, remember.
TurnTrace Agent::RunTurn(const TurnInput& in) {
  // The driver has finished speaking: the turn's deadline runs from now.
  if (modules_.model) modules_.model->BeginTurn();
  TurnTrace tr;
  SentenceOut out(in, *options_.clock, &tr);
  tr.turn = ++turn_;
  tr.backend = modules_.backend;
  unsaved_.reset();
  const std::optional<RefinedQuery> pressed = PressedQuery(in.button);
  tr.utterance = pressed ? pressed->utterance : in.utterance;
  if (!pressed) tr.heard_confidence = in.heard_confidence;

  const Telemetry t = SenseCar(&tr);
  EarlyVision early = StartPerceiving(in, tr.utterance, t, &tr);
  // "It's raining": the driver's answer to the belief's question is a fact
  // here and now, and the turn is the recommendation again with it.
  const std::optional<Weather> told = HeardWeatherFact(tr.utterance);
  if (told) TakeWeatherFact(*told, t, &tr);
  const RefinedQuery q = Refine(told ? std::string(kRecommendAgain) : tr.utterance, pressed, &tr);
  Perceive(in, t, q.metadata, &early, &tr);
  TurnContext ctx = Recall(q, t, &tr);
  ctx.actuation = GateAndActuate(q, pressed.has_value(), t, &tr);
  std::string model_line;
  Result<Response> response = Respond(q, &ctx, &out, &model_line, &tr);
  if (response.ok()) {
    tr.response = Explain(q, ctx, *response, told, &tr);
    const std::optional<long long> memory_id = Remember(q, t, *response, &tr);
    OfferProposal(t, *response, memory_id, &tr);
  }
  Conclude(model_line, q, ctx, &out, &tr);
  return tr;
}

RefinedQuery Agent::Refine(const std::string& utterance, const std::optional<RefinedQuery>& pressed,
                           TurnTrace* tr) {
  RefinedQuery q;
  if (pressed) {
    q = *pressed;
  } else {
    RefinerContext rctx;
    if (gate_.pending()) rctx.pending_function = gate_.pending()->call.name;
    rctx.metric_units = options_.units == Units::kMetric;
    Stopwatch sw(*options_.clock);
    Result<RefinedQuery> refined = modules_.refiner->Refine(utterance, rctx);
    tr->modules["refiner"].ms = sw.ms();
    if (refined.ok()) {
      q = std::move(*refined);
      Account("refiner", q.usage, tr);
    } else {
      q.utterance = tr->utterance;
      q.metadata.clarification = "Sorry, I couldn't process that: " + refined.status().message();
      tr->notes.push_back("refiner: " + refined.status().message());
    }
  }
  tr->refined = q.refined;
  tr->metadata = q.metadata;
  tr->service = ServiceType(q.metadata);
  return q;
}

TurnContext Agent::Recall(const RefinedQuery& q, const Telemetry& t, TurnTrace* tr) {
  TurnContext ctx;
  ctx.memory_enabled = options_.memory != nullptr;
  ctx.telemetry = t;
  ctx.scene = scene_;
  // A speed is planned for the worst plausible reading of the belief.
  if (q.metadata.intent == Intent::kRecommendSpeed && !belief_.empty())
    ctx.scene = belief_.WorstPlausible(t);
  ctx.scene_description = scene_description_;
  if (gate_.pending()) ctx.pending = *gate_.pending();
  ctx.last_proposal = last_proposal_;
  ctx.units = options_.units;
  RecallScenes(q, t, &ctx, tr);
  return ctx;
}

Result<Response> Agent::Respond(const RefinedQuery& q, TurnContext* ctx, SentenceOut* out,
                                std::string* model_line, TurnTrace* tr) {
  // The one line about the model this turn: said before the reply when the
  // modules before the responder already called for it.
  if (out->on()) {
    *model_line = TakeModelLine(*tr);
    for (const std::string& s : SplitSentences(*model_line)) out->Say(s);
    out->ReplyStarts();
    ctx->say = [out](const std::string& s) { out->Say(s); };
  }
  Stopwatch sw(*options_.clock);
  Result<Response> response = modules_.responder->Respond(q, *ctx);
  out->Streamed();
  tr->modules["responder"].ms = sw.ms();
  if (!response.ok()) {
    tr->response = "Sorry, I couldn't put an answer together: " + response.status().message();
    tr->notes.push_back("responder: " + response.status().message());
  } else {
    Account("responder", response->usage, tr);
  }
  return response;
}

std::string Agent::Explain(const RefinedQuery& q, const TurnContext& ctx, const Response& r,
                           const std::optional<Weather>& told, TurnTrace* tr) {
  std::string reply = r.text;
  if (told) {
    reply = "Thanks, I'll take it that it's " + std::string(FindWeather(*told)->taken_as) +
            " here. " + reply;
  }
  // Owning up to doubt, unless the driver's own choice for this place was kept.
  const bool own_choice =
      r.recommendation && r.recommendation->limiter == SpeedLimiter::kDriverPreference;
  if (q.metadata.intent == Intent::kRecommendSpeed && r.recommendation && !own_choice) {
    if (!belief_.empty()) SayBeforeTheQuestion(DoubtWords(belief_, ctx.telemetry), &reply);
    SayBeforeTheQuestion(FleetSentence(ctx.telemetry, ctx, *r.recommendation, tr), &reply);
  }
  return reply;
}

void Agent::OfferProposal(const Telemetry& t, const Response& r, std::optional<long long> memory_id,
                          TurnTrace* tr) {
  if (!r.proposal) return;
  // The guard sees every proposal, whichever backend wrote it.
  if (Status s = ValidateInScene(*r.proposal, t, scene_); !s.ok()) {
    tr->notes.push_back("dropped proposal: " + s.message());
    return;
  }
  PendingProposal p{*r.proposal, t.time_s, scene_, t, r.reason, memory_id};
  last_proposal_ = p;
  gate_.Offer(std::move(p));
  tr->proposal = r.proposal;
}

void Agent::Conclude(std::string model_line, const RefinedQuery& q, const TurnContext& ctx,
                     SentenceOut* out, TurnTrace* tr) {
  if (model_line.empty()) model_line = TakeModelLine(*tr);
  if (!model_line.empty()) tr->response = model_line + " " + tr->response;
  EndModelTurn(model_line, tr);
  // Said, not only noted: the page and the chat show no notes, and a driver
  // who thinks a choice was remembered expects it offered here next time.
  if (unsaved_) tr->response += " I couldn't save this in my memory: " + *unsaved_ + ".";
  out->Finish(tr->response);
  tr->command = ctx.actuation.command;
  tr->telemetry = ctx.telemetry;
  if (!scene_.Empty()) tr->scene = scene_;
  tr->scene_description = scene_.Empty() ? "" : scene_description_;
  tr->scene_source = scene_source_;
  if (!belief_.empty()) {
    tr->belief = belief_.Snapshot();
    if (q.metadata.intent == Intent::kRecommendSpeed) tr->planned_scene = ctx.scene;
  }
  if (tr->command) {
    spdlog::info("turn {}: {} -> {}", tr->turn, tr->command->call.name,
                 tr->command->ok ? "ok" : tr->command->error);
  }
  vehicle_->AdvanceBetweenTurns();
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

}  // namespace scadas
