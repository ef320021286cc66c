// The model as the responder (see llm_responder.hpp).
#include "llm_responder.hpp"

#include <algorithm>
#include <cmath>
#include <optional>
#include <string>
#include <vector>

#include "scadas/backends/openai/adequacy_guard.hpp"
#include "scadas/backends/openai/streaming.hpp"
#include "scadas/core/function_call.hpp"

namespace scadas::llm {
namespace {

nlohmann::json MemoryJson(const std::vector<MemoryHit>& hits) {
  nlohmann::json a = nlohmann::json::array();
  for (const auto& h : hits) {
    nlohmann::json road =
        h.road_offset_m ? nlohmann::json(std::round(*h.road_offset_m)) : nlohmann::json();
    a.push_back(
        // Two decimals: all a model needs, and the embedding's last bits
        // (OpenCV, faiss builds) then cannot change the prompt between
        // machines, which a recorded session replayed elsewhere relies on.
        {{"similarity", std::round(h.similarity * 100) / 100},
         {"decision", h.decision},
         {"confirmed_speed_mph",
          h.confirmed_speed_mph ? nlohmann::json(*h.confirmed_speed_mph) : nlohmann::json()},
         {"weather", ToString(h.facts.weather)},
         {"same_place", h.same_place},
         {"same_conditions", h.same_conditions},
         // Metres along this road (+ ahead, - behind), null on another road:
         // "here" to a driver is around here, as the local answer treats it.
         {"metres_along_this_road", road},
         {"when", h.when}});
  }
  return a;
}

}  // namespace

Result<Response> LlmResponder::Respond(const RefinedQuery& q, const TurnContext& c) {
  SpeedPolicyParams policy = policy_;
  policy.units = c.units;  // the ceiling in the driver's steps, as the local answer has it
  SpeedRecommendation safe = RecommendSpeed(c.scene, c.telemetry, policy);
  // The revisit rule, as the local answer keeps it: the driver's choice here
  // offered again, up to what was recommended here then.
  std::optional<double> offer_again;
  if (c.revisit && c.revisit->confirmed_speed_mph) {
    offer_again = RevisitOfferMph(*c.revisit->confirmed_speed_mph, c.revisit->recommended_speed_mph,
                                  safe.speed_mph, c.units);
  }
  const double bound = std::max(safe.speed_mph, offer_again.value_or(0.0));
  nlohmann::json data = {
      {"driver_said", q.utterance},
      {"request", q.refined},
      {"intent", IntentName(q.metadata)},
      {"telemetry", c.telemetry},
      {"scene", c.scene.Empty() ? nlohmann::json() : nlohmann::json(c.scene)},
      {"scene_description", c.scene_description},
      {"memory", MemoryJson(c.memory)},
      {"safe_speed_policy",
       {{"max_recommendation_mph", bound}, {"reason", SpeedReason(safe, c.scene, c.units)}}}};
  if (offer_again) {
    data["your_choice_here_before_mph"] = *c.revisit->confirmed_speed_mph;
    data["offer_again_mph"] = *offer_again;
  }
  // The revisit rule's other half, as the local responder keeps it: a
  // value the driver turned down here in these conditions is not offered
  // again unchanged.
  std::optional<long> turned_down;
  if (c.revisit && c.revisit->decision == "rejected" && c.revisit->recommended_speed_mph) {
    turned_down = std::lround(*c.revisit->recommended_speed_mph);
    data["you_turned_down_here_mph"] = *turned_down;
  }
  if (c.pending) data["pending_proposal"] = c.pending->call;
  const ActuationOutcome& a = c.actuation;
  if (a.command) data["action_result"] = *a.command;
  if (a.proposed) data["proposed_action"] = *a.proposed;
  if (a.refusal) data["refused_because"] = *a.refusal;
  if (q.metadata.clarification) data["clarifying_question"] = *q.metadata.clarification;
  auto fill = [&](size_t memories) {
    data["memory"] = MemoryJson(std::vector<MemoryHit>(
        c.memory.begin(),
        c.memory.begin() + static_cast<long>(std::min(memories, c.memory.size()))));
    return PromptLibrary::Fill(
        s_->Template("responder.txt"),
        {{"units", c.units == Units::kMetric ? "km/h" : "MPH"}, {"data", data.dump()}});
  };
  Result<std::string> system = fill(c.memory.size());
  if (!system.ok()) return system.status();
  ChatRequest req;
  req.module = "responder";
  req.response_format = s_->schemas["responder"];
  Response out;
  SpokenLimits limits = LimitsFor(c, bound);
  // Streaming: the "reply" string is taken out of the JSON as it arrives
  // and each sentence passed on once the guard has cleared its numbers
  // and claims; the first sentence it refuses stops the stream's voice
  // (the whole reply is then refused below, and answered on board).
  JsonStringField reply_field("reply");
  SentenceSplitter splitter;
  bool halted = false;
  if (c.say) {
    req.on_content = [&](std::string_view piece) {
      if (halted) return;
      std::vector<std::string> ready = splitter.Feed(reply_field.Feed(piece));
      if (reply_field.complete()) {
        if (std::optional<std::string> last = splitter.Flush()) ready.push_back(*last);
      }
      for (const std::string& sentence : ready) {
        if (!CheckSentence(sentence, limits).ok()) {
          halted = true;
          return;
        }
        c.say(sentence);
      }
    };
  }
  Result<ChatResponse> r = s_->Call(req, *system, q.utterance, &out.usage);
  // A prompt too big for the server's context: the recalled scenes (best
  // first) are what can give, halved until it fits.
  for (size_t keep = c.memory.size() / 2;
       !r.ok() && r.status().code() == Status::Code::kOutOfRange && !c.memory.empty(); keep /= 2) {
    system = fill(keep);
    if (!system.ok()) return system.status();
    r = s_->Call(req, *system, q.utterance, &out.usage);
    if (keep == 0) break;
  }
  if (!r.ok()) return r.status();
  Result<nlohmann::json> j = JsonObjectIn(r->content, "responder");
  if (!j.ok()) return j.status();
  if (!j->contains("reply") || !(*j)["reply"].is_string() ||
      (*j)["reply"].get<std::string>().empty()) {
    return Status::InvalidArgument("responder: the model's reply has no text");
  }
  out.text = (*j)["reply"].get<std::string>();
  if (Status st =
          CheckReplyText({out.text, s_->Template("responder.txt"), r->finish_reason}, q, c.units);
      !st.ok()) {
    return st;
  }
  // Each sentence as it would be spoken: no speed above the policy, no
  // change claimed that was not made.
  for (const std::string& sentence : SplitSentences(out.text)) {
    if (Status st = CheckSentence(sentence, limits); !st.ok()) return st;
  }
  if (a.proposed) {
    // A direct request's call is the actuator's, whatever the model wrote.
    out.proposal = a.proposed;
    out.reason = "you asked for it";
  } else if (j->contains("proposal") && !(*j)["proposal"].is_null()) {
    Result<FunctionCall> p = FunctionCallFromJson((*j)["proposal"]);
    if (!p.ok()) return Status::InvalidArgument("responder: " + p.status().message());
    if (Status st = ValidateFunctionCall(*p, c.telemetry); !st.ok()) {
      return Status::InvalidArgument("responder: the model proposed " + CallText(*p) + ": " +
                                     st.message());
    }
    if (p->Is(AdasFunction::kSetSpeed) && p->arguments["speed"].get<double>() > bound + 1e-9) {
      return Status::OutOfRange("responder: the model recommended " + p->arguments["speed"].dump() +
                                " MPH, above the safe-speed policy's " +
                                std::to_string(static_cast<int>(bound)) + " MPH");
    }
    if (p->Is(AdasFunction::kSetSpeed) && turned_down &&
        std::lround(p->arguments["speed"].get<double>()) == *turned_down) {
      return Status::InvalidArgument("responder: the model offered " +
                                     std::to_string(*turned_down) +
                                     " MPH again, which the driver turned down here");
    }
    out.proposal = *p;
    out.reason = SpeedReason(safe, c.scene, c.units);
    out.recommendation = safe;
  }
  return out;
}

}  // namespace scadas::llm
