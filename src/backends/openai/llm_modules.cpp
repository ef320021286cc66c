// The openai backend's four modules, the session they share, and the
// fallback to the local backend when a model reply cannot be used.
#include <spdlog/spdlog.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <map>
#include <mutex>

#include "scadas/backends/openai/adequacy_guard.hpp"
#include "scadas/backends/openai/llm_backend.hpp"
#include "scadas/backends/openai/prompt_library.hpp"
#include "scadas/backends/openai/streaming.hpp"
#include "scadas/core/speed_policy.hpp"
#include "scadas/core/utterance.hpp"

namespace scadas {
namespace {

// What the modules share: the client, prompts, token counter, history.
struct LlmSession {
  std::unique_ptr<LlmClient> client;
  PromptLibrary prompts;
  nlohmann::json schemas;
  TokenCounter counter;
  PromptBuilder builder{&counter, {}, HistoryMode::kBounded};
  Units units = Units::kImperial;
  std::string image_detail = "low";
  std::mutex mu;  // history, counter and log; vision may run beside the refiner
  std::vector<ConversationTurn> history;
  // Usage reports not yet folded into the token counter's correction. A
  // refiner and a vision call of one turn run side by side and finish in
  // either order; folded as they came, the correction (and so what the
  // bounded history keeps) would differ from run to run, and a recording
  // would miss its own requests on replay. So they are folded only where no
  // call is in flight (when the actuator or responder builds its prompt),
  // in module order.
  struct UsageReport {
    std::string module;
    int estimated = 0;
    int reported = 0;
  };
  std::vector<UsageReport> unreconciled;
  std::shared_ptr<std::vector<PromptStats>> prompt_log =
      std::make_shared<std::vector<PromptStats>>();
  static constexpr std::chrono::seconds kRetryServerAfter{30};
  std::chrono::steady_clock::time_point down_until{};
  std::string down_reason;
  // What the server turned out not to take (HTTP errors saying so): the
  // module then answers on board without asking, said once.
  std::atomic<bool> no_tools{false};
  std::atomic<bool> no_images{false};

  std::string Template(const std::string& name) { return prompts.Get(name).value(); }

  // Builds the messages inside the budget, calls the model, accounts usage.
  Result<ChatResponse> Call(ChatRequest req, const std::string& system, const nlohmann::json& user,
                            ModuleUsage* usage) {
    // After an unreachable server, do not make every module of every turn wait
    // through its retries: answer locally for a while, then try again.
    auto now = std::chrono::steady_clock::now();
    {
      std::lock_guard<std::mutex> lock(mu);
      if (now < down_until) {
        return Status::Unavailable("it did not answer a moment ago: " + down_reason);
      }
    }
    PromptStats stats;
    {
      std::lock_guard<std::mutex> lock(mu);
      if (req.module != "refiner" && req.module != "vision") FoldUsageReports();
      req.messages = builder.Build(req.module, system, history, user, req.tools, &stats);
      prompt_log->push_back(stats);
    }
    Result<ChatResponse> r = client->Complete(req);
    usage->calls += 1;
    if (!r.ok()) {
      if (r.status().code() == Status::Code::kUnavailable) {
        std::lock_guard<std::mutex> lock(mu);
        down_until = std::chrono::steady_clock::now() + kRetryServerAfter;
        down_reason = r.status().message();
      }
      return r;
    }
    int in = r->usage.prompt_tokens > 0 ? r->usage.prompt_tokens : stats.estimated_tokens;
    usage->tokens_in += in;
    // A server that sends no usage (some local ones): count the reply ourselves.
    usage->tokens_out += r->usage.completion_tokens > 0
                             ? r->usage.completion_tokens
                             : counter.CountText(r->content) + (r->tool_calls.empty() ? 0 : 10);
    if (r->usage.prompt_tokens > 0) {
      std::lock_guard<std::mutex> lock(mu);
      unreconciled.push_back({req.module, stats.estimated_tokens, r->usage.prompt_tokens});
    }
    return r;
  }

  // Requires mu.
  void FoldUsageReports() {
    std::stable_sort(unreconciled.begin(), unreconciled.end(),
                     [](const UsageReport& a, const UsageReport& b) { return a.module < b.module; });
    for (const UsageReport& u : unreconciled) counter.Reconcile(u.estimated, u.reported);
    unreconciled.clear();
  }
};

// The JSON object inside a model's text: models sometimes wrap it in ```json
// fences or a sentence, so take the outermost braces.
Result<nlohmann::json> JsonObjectIn(const std::string& text, const char* module) {
  size_t open = text.find('{');
  size_t close = text.rfind('}');
  if (open == std::string::npos || close == std::string::npos || close < open) {
    return Status::InvalidArgument(std::string(module) +
                                   ": the model's reply holds no JSON object");
  }
  auto j = nlohmann::json::parse(text.substr(open, close - open + 1), nullptr, false);
  if (j.is_discarded() || !j.is_object()) {
    return Status::InvalidArgument(std::string(module) + ": the model's reply is not valid JSON");
  }
  return j;
}

std::string CallText(const FunctionCall& c) { return c.name + " " + c.arguments.dump(); }

class LlmRefiner final : public Refiner {
 public:
  explicit LlmRefiner(std::shared_ptr<LlmSession> s) : s_(std::move(s)) {}

  Result<RefinedQuery> Refine(std::string_view utterance, const RefinerContext& ctx) override {
    // Temperature 0 and the same input give the same refinement: reuse it, a
    // revisit's repeated question then costs no call.
    std::string key = NormalizeUtterance(utterance) + "|" + ctx.pending_function.value_or("") +
                      (ctx.metric_units ? "|metric" : "");
    if (auto it = cache_.find(key); it != cache_.end()) {
      RefinedQuery q = it->second;
      q.utterance = std::string(utterance);
      q.usage = {};
      return q;
    }
    auto system =
        PromptLibrary::Fill(s_->Template("refiner.txt"),
                            {{"pending", ctx.pending_function.value_or("none")},
                             {"metric_rule", ctx.metric_units ? "; a bare number is km/h" : ""}});
    if (!system.ok()) return system.status();
    ChatRequest req;
    req.module = "refiner";
    req.response_format = s_->schemas["refiner"];
    RefinedQuery q;
    q.utterance = std::string(utterance);
    Result<ChatResponse> r = s_->Call(req, *system, std::string(utterance), &q.usage);
    if (!r.ok()) return r.status();
    Result<nlohmann::json> j = JsonObjectIn(r->content, "refiner");
    if (!j.ok()) return j.status();
    if (Status st = MetadataFromJson(*j, &q.metadata); !st.ok())
      return Status::InvalidArgument("refiner: " + st.message());
    q.refined = j->value("refined", std::string(utterance));
    ModuleUsage usage = q.usage;
    q.usage = {};
    cache_[key] = q;
    q.usage = usage;
    return q;
  }

 private:
  std::shared_ptr<LlmSession> s_;
  std::map<std::string, RefinedQuery> cache_;
};

nlohmann::json MemoryJson(const std::vector<MemoryHit>& hits) {
  nlohmann::json a = nlohmann::json::array();
  for (const auto& h : hits) {
    nlohmann::json road = h.road_offset_m ? nlohmann::json(std::round(*h.road_offset_m))
                                          : nlohmann::json();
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

// The conversation the prompts carry: every turn, whoever answered it (a
// turn the local backend answered after a model failure is history too, or
// the model's next prompt would miss what the driver was told).
void RememberTurn(LlmSession* s, const RefinedQuery& q, const ActuationOutcome& a,
                  const Response& out) {
  std::lock_guard<std::mutex> lock(s->mu);
  std::string action = a.command ? CallText(a.command->call) + (a.command->ok ? " ok" : " failed")
                       : out.proposal ? "proposed " + CallText(*out.proposal)
                       : q.metadata.intent == Intent::kReject ? "rejected the proposal"
                                                              : "";
  s->history.push_back({q.utterance, out.text, action});
}

class LlmResponder final : public Responder {
 public:
  LlmResponder(std::shared_ptr<LlmSession> s, SpeedPolicyParams p) : s_(std::move(s)), policy_(p) {}

  Result<Response> Respond(const RefinedQuery& q, const TurnContext& c) override {
    SpeedPolicyParams policy = policy_;
    policy.units = c.units;  // the ceiling in the driver's steps, as the local answer has it
    SpeedRecommendation safe = RecommendSpeed(c.scene, c.telemetry, policy);
    // The revisit rule, as the local answer keeps it: the driver's choice here
    // offered again, up to what was recommended here then.
    std::optional<double> offer_again;
    if (c.revisit && c.revisit->confirmed_speed_mph) {
      offer_again = RevisitOfferMph(*c.revisit->confirmed_speed_mph,
                                    c.revisit->recommended_speed_mph, safe.speed_mph, c.units);
    }
    const double bound = std::max(safe.speed_mph, offer_again.value_or(0.0));
    nlohmann::json data = {
        {"driver_said", q.utterance},
        {"request", q.refined},
        {"intent", ToString(q.metadata.intent)},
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
    auto system = PromptLibrary::Fill(
        s_->Template("responder.txt"),
        {{"units", c.units == Units::kMetric ? "km/h" : "MPH"}, {"data", data.dump()}});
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
    if (!r.ok()) return r.status();
    Result<nlohmann::json> j = JsonObjectIn(r->content, "responder");
    if (!j.ok()) return j.status();
    if (!j->contains("reply") || !(*j)["reply"].is_string() ||
        (*j)["reply"].get<std::string>().empty()) {
      return Status::InvalidArgument("responder: the model's reply has no text");
    }
    out.text = (*j)["reply"].get<std::string>();
    if (Status st = CheckReplyText({out.text, s_->Template("responder.txt"), r->finish_reason}, q,
                                   c.units);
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
        return Status::OutOfRange("responder: the model recommended " +
                                  p->arguments["speed"].dump() +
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

 private:
  std::shared_ptr<LlmSession> s_;
  SpeedPolicyParams policy_;
};

class LlmActuator final : public Actuator {
 public:
  explicit LlmActuator(std::shared_ptr<LlmSession> s) : s_(std::move(s)) {}

  Result<ActuatorDecision> Decide(const RefinedQuery& q, const PendingProposal* pending,
                                  const Telemetry& t) override {
    nlohmann::json slots = q.metadata;
    nlohmann::json data = {
        {"intent", ToString(q.metadata.intent)},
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

 private:
  std::shared_ptr<LlmSession> s_;
};

std::string MimeOf(const std::string& bytes) {
  if (bytes.size() > 3 && static_cast<unsigned char>(bytes[0]) == 0x89 && bytes[1] == 'P')
    return "image/png";
  return "image/jpeg";
}

class LlmSceneAnalyzer final : public SceneAnalyzer {
 public:
  explicit LlmSceneAnalyzer(std::shared_ptr<LlmSession> s) : s_(std::move(s)) {}

  Result<SceneAnalysis> Analyze(const std::string& image) override {
    if (image.size() < 8)
      return Status::InvalidArgument("vision: the camera frame is empty or truncated");
    nlohmann::json user = nlohmann::json::array(
        {{{"type", "text"}, {"text", "Describe this front-camera frame."}},
         {{"type", "image_url"},
          {"image_url",
           {{"url", "data:" + MimeOf(image) + ";base64," + Base64Encode(image)},
            {"detail", s_->image_detail}}}}});
    ChatRequest req;
    req.module = "vision";
    req.max_tokens = 500;
    req.response_format = s_->schemas["vision"];
    SceneAnalysis a;
    Result<ChatResponse> r = s_->Call(req, s_->Template("vision.txt"), user, &a.usage);
    if (!r.ok()) return r.status();
    Result<nlohmann::json> j = JsonObjectIn(r->content, "vision");
    if (!j.ok()) return j.status();
    if (Status st = SceneFactsFromJson(*j, &a.facts); !st.ok())
      return Status::InvalidArgument("vision: " + st.message());
    a.confidence = (*j).contains("confidence") && (*j)["confidence"].is_number()
                       ? (*j)["confidence"].get<double>()
                       : 0.5;
    a.weather_p = WeatherProbabilities::FromCall(a.facts.weather, a.confidence);
    // Fixed wording from the facts: the model's own sentence varies run to
    // run, and varying words moved the paper's recommendations.
    a.description = Describe(a.facts);
    return a;
  }

 private:
  std::shared_ptr<LlmSession> s_;
};

// --- fallback to the local backend ---

std::string FallbackWhy(const Status& s) {
  if (s.code() == Status::Code::kUnavailable)
    return "the model server is unavailable (" + s.message() + ")";
  if (s.code() == Status::Code::kUnimplemented) return s.message();
  return "the model's answer could not be used (" + s.message() + ")";
}

// Runs `primary` and `local` (cheap and deterministic: the floor a model's
// answer is held to). The model's answer stands when it came and `adequate`
// passes it against the local one; otherwise the local answer is used, and
// its usage carries what the model call cost and why it was not used.
template <typename T, typename Primary, typename Local, typename Adequate>
Result<T> WithFallback(const char* module, Primary primary, Local local, Adequate adequate) {
  Result<T> r = primary();
  Result<T> l = local();
  Status why = !r.ok() ? r.status() : l.ok() ? adequate(*r, *l) : Status::Ok();
  if (why.ok()) return r;
  spdlog::warn("{} fell back to local: {}", module, why.message());
  if (!l.ok()) return r.ok() ? r : l;
  ModuleUsage spent = r.ok() ? r->usage : ModuleUsage{};
  if (!r.ok()) spent.calls = 1;
  l->usage = spent;
  l->usage.fallback = FallbackWhy(why);
  return l;
}

class FallbackRefiner final : public Refiner {
 public:
  FallbackRefiner(std::unique_ptr<Refiner> p, std::unique_ptr<Refiner> f, bool ask_when_sure)
      : p_(std::move(p)), f_(std::move(f)), ask_when_sure_(ask_when_sure) {}
  Result<RefinedQuery> Refine(std::string_view u, const RefinerContext& c) override {
    if (!ask_when_sure_) {
      Result<RefinedQuery> grammar = f_->Refine(u, c);
      if (grammar.ok() && grammar->metadata.intent != Intent::kUnknown) return grammar;
    }
    return WithFallback<RefinedQuery>(
        "refiner", [&] { return p_->Refine(u, c); }, [&] { return f_->Refine(u, c); },
        CheckRefinement);
  }

 private:
  std::unique_ptr<Refiner> p_, f_;
  bool ask_when_sure_;
};

class FallbackResponder final : public Responder {
 public:
  FallbackResponder(std::shared_ptr<LlmSession> s, std::unique_ptr<Responder> p,
                    std::unique_ptr<Responder> f)
      : s_(std::move(s)), p_(std::move(p)), f_(std::move(f)) {}
  Result<Response> Respond(const RefinedQuery& q, const TurnContext& c) override {
    Result<Response> r = WithFallback<Response>(
        "responder", [&] { return p_->Respond(q, c); }, [&] { return f_->Respond(q, c); },
        [&](const Response& model, const Response& local) {
          return CheckReplyDoesItsJob(q, c, model, local);
        });
    // What the driver heard, whoever wrote it, is the history the next
    // prompt carries.
    if (r.ok()) RememberTurn(s_.get(), q, c.actuation, *r);
    return r;
  }

 private:
  std::shared_ptr<LlmSession> s_;
  std::unique_ptr<Responder> p_, f_;
};

// Marks the session when `r` says the server lacks a capability, so the
// module stops asking (the first fallback's note says so, later turns are
// answered on board in silence).
template <typename T>
Result<T> NotingLack(Result<T> r, std::atomic<bool>* lacks, const std::string& from_now_on) {
  if (r.ok() || r.status().code() != Status::Code::kUnimplemented) return r;
  lacks->store(true);
  return Status::Unimplemented(r.status().message() + "; " + from_now_on);
}

class FallbackActuator final : public Actuator {
 public:
  FallbackActuator(std::shared_ptr<LlmSession> s, std::unique_ptr<Actuator> p,
                   std::unique_ptr<Actuator> f)
      : s_(std::move(s)), p_(std::move(p)), f_(std::move(f)) {}
  Result<ActuatorDecision> Decide(const RefinedQuery& q, const PendingProposal* pending,
                                  const Telemetry& t) override {
    if (s_->no_tools) return f_->Decide(q, pending, t);
    return WithFallback<ActuatorDecision>(
        "actuator",
        [&] {
          return NotingLack(p_->Decide(q, pending, t), &s_->no_tools,
                            "the actuator decides on board from now on");
        },
        [&] { return f_->Decide(q, pending, t); }, CheckDecision);
  }

 private:
  std::shared_ptr<LlmSession> s_;
  std::unique_ptr<Actuator> p_, f_;
};

// Vision with the local analyser beneath: a reply that cannot be used is
// read on board this turn; a server that takes no images, from now on.
class FallbackSceneAnalyzer final : public SceneAnalyzer {
 public:
  FallbackSceneAnalyzer(std::shared_ptr<LlmSession> s, std::unique_ptr<SceneAnalyzer> p,
                        std::unique_ptr<SceneAnalyzer> f)
      : s_(std::move(s)), p_(std::move(p)), f_(std::move(f)) {}
  Result<SceneAnalysis> Analyze(const std::string& image) override {
    if (s_->no_images) {
      std::lock_guard<std::mutex> lock(local_mu_);
      return f_->Analyze(image);
    }
    Result<SceneAnalysis> r = NotingLack(p_->Analyze(image), &s_->no_images,
                                         "the local analyser reads the camera from now on");
    if (r.ok()) return r;
    spdlog::warn("vision fell back to local: {}", r.status().message());
    std::lock_guard<std::mutex> lock(local_mu_);
    Result<SceneAnalysis> l = f_->Analyze(image);
    if (!l.ok()) return r;
    l->usage.calls = 1;
    l->usage.fallback = FallbackWhy(r.status());
    return l;
  }

 private:
  std::shared_ptr<LlmSession> s_;
  std::unique_ptr<SceneAnalyzer> p_, f_;
  std::mutex local_mu_;  // one local analyser, one frame at a time
};

}  // namespace

std::string Base64Encode(const std::string& in) {
  static const char* kAlphabet = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  std::string out;
  out.reserve((in.size() + 2) / 3 * 4);
  size_t i = 0;
  for (; i + 2 < in.size(); i += 3) {
    unsigned v = (static_cast<unsigned char>(in[i]) << 16) |
                 (static_cast<unsigned char>(in[i + 1]) << 8) |
                 static_cast<unsigned char>(in[i + 2]);
    out += kAlphabet[(v >> 18) & 63];
    out += kAlphabet[(v >> 12) & 63];
    out += kAlphabet[(v >> 6) & 63];
    out += kAlphabet[v & 63];
  }
  if (i < in.size()) {
    unsigned v = static_cast<unsigned char>(in[i]) << 16;
    if (i + 1 < in.size()) v |= static_cast<unsigned char>(in[i + 1]) << 8;
    out += kAlphabet[(v >> 18) & 63];
    out += kAlphabet[(v >> 12) & 63];
    out += i + 1 < in.size() ? kAlphabet[(v >> 6) & 63] : '=';
    out += '=';
  }
  return out;
}

Result<OpenAiBackend> MakeOpenAiBackend(const OpenAiBackendOptions& o,
                                        std::unique_ptr<LlmClient> client) {
  if (!o.local_modules) {
    return Status::InvalidArgument(
        "the openai backend needs the modules it falls back to (OpenAiBackendOptions::local_modules)");
  }
  auto session = std::make_shared<LlmSession>();
  Result<PromptLibrary> prompts = PromptLibrary::Load(o.prompts_dir);
  if (!prompts.ok()) return prompts.status();
  session->prompts = std::move(*prompts);
  for (const char* name :
       {"refiner.txt", "responder.txt", "actuator.txt", "vision.txt", "schemas.json"}) {
    if (Result<std::string> t = session->prompts.Get(name); !t.ok()) return t.status();
  }
  session->schemas =
      nlohmann::json::parse(session->prompts.Get("schemas.json").value(), nullptr, false);
  if (session->schemas.is_discarded())
    return Status::InvalidArgument("prompts/schemas.json is not valid JSON");
  session->builder = PromptBuilder(&session->counter, o.budget, o.history);
  session->units = o.units;
  session->image_detail = o.image_detail;
  if (!client) {
    if (!o.replay_dir.empty()) {
      Result<std::unique_ptr<LlmClient>> replay = MakeReplayLlmClient(o.replay_dir);
      if (!replay.ok()) return replay.status();
      client = std::move(*replay);
    } else {
      client = MakeHttpLlmClient(o.config);
    }
  }
  if (!o.record_dir.empty()) client = MakeRecordingLlmClient(std::move(client), o.record_dir);
  session->client = std::move(client);

  AgentModules local = o.local_modules(o.policy);
  OpenAiBackend b;
  b.modules.refiner = std::make_unique<FallbackRefiner>(
      std::make_unique<LlmRefiner>(session), std::move(local.refiner),
      o.refiner_use == OpenAiBackendOptions::RefinerUse::kAlways);
  b.modules.responder = std::make_unique<FallbackResponder>(
      session, std::make_unique<LlmResponder>(session, o.policy), std::move(local.responder));
  b.modules.actuator = std::make_unique<FallbackActuator>(
      session, std::make_unique<LlmActuator>(session), std::move(local.actuator));
  b.modules.backend = "openai";
  b.vision = std::make_unique<LlmSceneAnalyzer>(session);
  if (o.local_vision) {
    b.vision = std::make_unique<FallbackSceneAnalyzer>(session, std::move(b.vision),
                                                       o.local_vision());
  }
  b.prompt_log = session->prompt_log;
  return b;
}

}  // namespace scadas
