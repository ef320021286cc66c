#include "scadas/model_server/scripted_chat_model.hpp"

#include <cctype>

#include "scadas/backends/local/local_modules.hpp"
#include "scadas/core/actuator.hpp"
#include "scadas/core/adas_functions.hpp"
#include "scadas/core/refiner.hpp"

namespace scadas::testing {

std::string ModuleOf(const nlohmann::json& body) {
  std::string system = body["messages"][0]["content"].get<std::string>();
  if (system.find("request refiner") != std::string::npos) return "refiner";
  if (system.find("scene analyser") != std::string::npos) return "vision";
  if (system.find("actuator") != std::string::npos) return "actuator";
  return "responder";
}

namespace {

nlohmann::json DataOf(const nlohmann::json& body) {
  std::string system = body["messages"][0]["content"].get<std::string>();
  size_t a = system.find("<data>\n"), b = system.find("\n</data>");
  return nlohmann::json::parse(system.substr(a + 7, b - a - 7));
}

std::string LastUser(const nlohmann::json& body) {
  const auto& m = body["messages"].back()["content"];
  return m.is_string() ? m.get<std::string>() : "";
}

}  // namespace

CannedReply ScriptedChatModel::operator()(const ReceivedRequest& req) {
  // Not a chat request: what a server without the endpoint answers.
  std::optional<nlohmann::json> chat = ChatRequestBody(req);
  if (!chat) return NotFoundReply();
  nlohmann::json body = std::move(*chat);
  std::string module = ModuleOf(body);
  int prompt_tokens = counter.CountMessages(body["messages"]) +
                      counter.CountTools(body.value("tools", nlohmann::json()));
  if (override_reply) {
    if (auto r = override_reply(module, body)) return *r;
  }
  if (module == "refiner") {
    auto refiner = MakeLocalRefiner();
    std::string pending;
    std::string system = body["messages"][0]["content"].get<std::string>();
    size_t p = system.find("proposal awaiting the driver's decision: ");
    if (p != std::string::npos) pending = system.substr(p + 41);
    while (!pending.empty() && std::isspace(static_cast<unsigned char>(pending.back())))
      pending.pop_back();
    RefinerContext ctx;
    if (!pending.empty() && pending != "none") ctx.pending_function = pending;
    RefinedQuery q = *refiner->Refine(LastUser(body), ctx);
    nlohmann::json j = q.metadata;
    j["refined"] = q.refined;
    return TextReply(j.dump(), prompt_tokens, 40);
  }
  if (module == "vision") {
    return TextReply(
        R"({"road_type":"highway","weather":"fog","visibility_m":60,"traffic":"light","light":"day","confidence":0.9,"description":"foggy highway"})",
        prompt_tokens, 50);
  }
  nlohmann::json data = DataOf(body);
  if (module == "actuator") {
    // The local actuator's rules on what the prompt's data says: decisions on
    // the pending proposal and direct requests ("keep more distance") alike.
    RefinedQuery q;
    q.refined = data.value("request", "");
    nlohmann::json meta = {{"intent", data["intent"]}, {"slots", data["slots"]}};
    std::optional<PendingProposal> pending;
    if (!data["pending_proposal"].is_null()) {
      Result<FunctionCall> call = FunctionCallFromJson(data["pending_proposal"]);
      if (call.ok()) {
        pending.emplace();
        pending->call = *call;
      }
    }
    nlohmann::json car = data["car"];
    for (auto it = car.begin(); it != car.end();) it = it->is_null() ? car.erase(it) : ++it;
    Telemetry t;
    if (MetadataFromJson(meta, &q.metadata).ok() && TelemetryFromJson(car, &t).ok()) {
      Result<ActuatorDecision> d = MakeLocalActuator()->Decide(q, pending ? &*pending : nullptr, t);
      if (d.ok() && (d->execute || d->propose)) {
        const FunctionCall& call = d->execute ? *d->execute : *d->propose;
        return ToolCallReply(call.name, call.arguments);
      }
      if (d.ok() && d->refusal) return TextReply(*d->refusal, prompt_tokens, 10);
    }
    return TextReply("Nothing to do.", prompt_tokens, 5);
  }
  // In the schema's order, "reply" first, as a model writes it (and as a
  // stream then delivers the words before the proposal).
  nlohmann::ordered_json reply = {{"reply", "OK."}, {"proposal", nullptr}};
  if (data["intent"] == "recommend_speed") {
    // As the prompt asks: what the revisit rule offers again at this place
    // in these conditions if there is one, else the policy's ceiling.
    int v = data.contains("offer_again_mph")
                ? data["offer_again_mph"].get<int>()
                : data["safe_speed_policy"]["max_recommendation_mph"].get<int>();
    if (data.value("you_turned_down_here_mph", -1) == v) {
      reply["reply"] = "You turned down " + std::to_string(v) +
                       " MPH here last time, so I won't offer it again.";
    } else {
      reply["reply"] =
          "I recommend " + std::to_string(v) + " MPH. Would you like to apply this setting?";
      reply["proposal"] = {{"name", "set_speed"}, {"arguments", {{"speed", v}}}};
    }
  } else if (data.contains("action_result")) {
    // What was applied, with its value, as the adequacy guard asks.
    const nlohmann::json& done = data["action_result"];
    const nlohmann::json& args = done["arguments"];
    std::string name = done.value("name", "");
    if (!done.value("ok", false)) {
      reply["reply"] = "I couldn't apply it, so nothing was changed.";
    } else if (name != "set_speed" && FindAdasFunction(name) != nullptr) {
      reply["reply"] = DoneSentence(FunctionCall{name, args}, Units::kImperial);
    } else {
      reply["reply"] = "Speed has been set to " + args["speed"].dump() + " MPH.";
    }
  } else if (data["intent"] == "query_scene" && data["scene"].is_object()) {
    reply["reply"] = "It's " + data["scene"].value("weather", std::string("unknown")) +
                     " weather on this " + data["scene"].value("road_type", std::string("road")) +
                     ": " + data.value("scene_description", std::string("")) + ".";
  } else if (data["intent"] == "query_status") {
    reply["reply"] = "Your set speed is " + data["telemetry"]["set_speed_mph"].dump() + " MPH.";
  }
  return TextReply(reply.dump(), prompt_tokens, 30);
}

}  // namespace scadas::testing
