// The model as the actuator (see llm_actuator.hpp).
#include "llm_actuator.hpp"

#include <string>

#include "scadas/core/adas_functions.hpp"

namespace scadas::llm {

Result<ActuatorDecision> LlmActuator::Decide(const RefinedQuery& q, const PendingProposal* pending,
                                             const Telemetry& t) {
  nlohmann::json slots = q.metadata;
  nlohmann::json data = {
      {"intent", IntentName(q.metadata)},
      {"slots", slots["slots"]},
      {"request", q.refined},
      {"pending_proposal", pending ? nlohmann::json(pending->call) : nlohmann::json()},
      {"car",
       {{"set_speed_mph", t.set_speed_mph ? nlohmann::json(*t.set_speed_mph) : nlohmann::json()},
        {"speed_mph", t.speed_mph},
        {"gap", t.gap},
        {"lane_keeping", t.lane_keeping},
        {"speed_limit_mph",
         t.speed_limit_mph ? nlohmann::json(*t.speed_limit_mph) : nlohmann::json()}}}};
  auto system = PromptLibrary::Fill(s_->Template("actuator.txt"), {{"data", data.dump()}});
  if (!system.ok()) return system.status();
  ChatRequest req;
  req.module = "actuator";
  req.tools = AdasToolSchemas();
  req.tool_choice = "auto";
  ActuatorDecision d;
  Result<ChatResponse> r = s_->Call(req, *system, q.utterance, &d.usage);
  if (!r.ok()) return r.status();
  if (r->tool_calls.size() > 1) {
    return Status::InvalidArgument("actuator: the model asked for " +
                                   std::to_string(r->tool_calls.size()) + " actions at once");
  }
  if (r->tool_calls.empty()) {
    d.refusal = r->content.empty() ? "there is nothing to do" : r->content;
    return d;
  }
  const FunctionCall& call = r->tool_calls.front();
  if (Status st = ValidateFunctionCall(call, t); !st.ok()) {
    return Status::InvalidArgument("actuator: the model called " + CallText(call) + ": " +
                                   st.message());
  }
  bool decision = q.metadata.intent == Intent::kConfirm || q.metadata.intent == Intent::kModify;
  if (decision)
    d.execute = call;
  else
    d.propose = call;
  return d;
}

}  // namespace scadas::llm
