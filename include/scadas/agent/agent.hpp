// Agent: one conversational turn through Refiner -> context -> Actuator ->
// Responder, with the confirmation gate and the function-call guard between
// the reasoning modules and the vehicle.
//
// The agent owns the dialogue state (the pending proposal, the current scene)
// and borrows the vehicle and, when given, the scene analyser. Not thread-safe:
// one turn at a time (a server serialises turns onto one agent).
#pragma once

#include <functional>
#include <future>
#include <memory>
#include <optional>
#include <string>

#include "scadas/agent/confirmation_gate.hpp"
#include "scadas/agent/scene_belief.hpp"
#include "scadas/core/actuator.hpp"
#include "scadas/core/agent_modules.hpp"
#include "scadas/core/clock.hpp"
#include "scadas/core/refiner.hpp"
#include "scadas/core/responder.hpp"
#include "scadas/core/scene_analyzer.hpp"
#include "scadas/core/turn_trace.hpp"
#include "scadas/core/units.hpp"
#include "scadas/core/vehicle.hpp"
#include "scadas/memory/scene_memory.hpp"

namespace scadas {

class SentenceOut;

struct AgentOptions {
  Units units = Units::kImperial;
  double proposal_timeout_s = 60;
  // Borrowed, may be null (no memory); must outlive the agent. With a memory,
  // recommendation turns record their scene and recommendation, decisions and
  // commands are recorded, and past scenes ground the reply (the revisit rule).
  SceneMemory* memory = nullptr;
  // With a memory: when this turn's frame shows the same conditions as a
  // scene stored at this place (SceneMemory::RecallSameView), its facts are
  // reused and the vision call is skipped (the paper's 8-17 s).
  bool reuse_remembered_views = true;
  // The scene belief: at most this many of the vehicle's recent frames not
  // yet fused are read by vision at a turn (the newest ones), and how the
  // belief weighs them.
  int belief_frames = 6;
  BeliefParams belief;
  // Times the modules and ages recalled scenes (borrowed; must outlive the agent).
  const Clock* clock = &Clock::Real();
  // Words from a recogniser (TurnInput::heard_confidence) heard less surely
  // than this are not taken as a decision: a "yes" is asked back ("Did you
  // say "yes"?") and nothing is applied. docs/speech.md says how it was chosen.
  double min_decision_confidence = 0.5;
  // The same for a request that would propose a change ("set the speed to
  // forty five"): below this it is asked back, not proposed.
  double min_request_confidence = 0.1;
};

// A decision the driver made on the screen rather than in words: the page's
// Confirm and Cancel buttons. It answers the pending proposal as it stands,
// so neither the refiner nor the actuator is asked what it means; a Confirm
// still has to pass the gate (fresh, same conditions) and the guard (schema,
// bounds) as a spoken "yes" does, and with nothing pending it executes nothing.
enum class ButtonPress { kNone, kConfirm, kCancel };

struct TurnInput {
  std::string utterance;             // ignored when `button` is pressed
  std::optional<SceneFacts> scene;   // facts given directly: vision is skipped
  std::optional<std::string> frame;  // encoded camera image for the vision module
  // When set, the reply is passed on here sentence by sentence: on the
  // openai backend each sentence as soon as it has streamed in and the guard
  // has cleared it, the rest (or the on-board answer) when the turn ends.
  // Together the sentences are TurnTrace::response.
  std::function<void(const std::string& sentence)> on_sentence = {};
  ButtonPress button = ButtonPress::kNone;
  // The recogniser's confidence in `utterance` (Transcript::confidence) when
  // it was spoken; null for typed words.
  std::optional<double> heard_confidence = std::nullopt;
};

// How sure the recogniser must be of spoken words (TurnInput::heard_confidence)
// before a reading with this intent may act: a decision on the pending
// proposal needs min_decision_confidence, a request that proposes a change
// min_request_confidence, anything else nothing. Below it the words are asked
// back. The evaluation scores spoken words by the same rule.
double HeardConfidenceNeeded(Intent intent, const AgentOptions& options);

class Agent {
 public:
  // `vehicle` must outlive the agent; `vision` may be null (no camera analysis).
  Agent(AgentModules modules, Vehicle* vehicle, SceneAnalyzer* vision, AgentOptions options = {});
  Agent(const Agent&) = delete;
  Agent& operator=(const Agent&) = delete;

  // Runs one turn. Never throws; failures of a module end up in the reply and
  // the trace's notes, and nothing is actuated by a failed turn.
  TurnTrace RunTurn(const TurnInput& input);

  const PendingProposal* pending() const { return gate_.pending(); }
  const SceneBelief& belief() const { return belief_; }

 private:
  // What was started or found before the refiner answered: vision running
  // beside it, or a remembered view that makes vision unnecessary.
  struct FrameReading {
    CameraFrame frame;
    Result<SceneAnalysis> analysis = Status::Internal("vision did not run");
  };
  struct TimedReadings {
    std::vector<FrameReading> readings;
    double ms = 0;
  };
  struct EarlyVision {
    std::future<TimedReadings> future;
    std::optional<RememberedView> remembered;
  };

  // The turn's stages, in the order RunTurn runs them.
  // Perceive: the car's telemetry (invalid, with a note, when it cannot be read).
  Telemetry SenseCar(TurnTrace* trace);
  // Perceive: picks the turn's frame, and starts reading it beside the
  // refiner when the words already ask about the road.
  EarlyVision StartPerceiving(const TurnInput& input, const std::string& words, const Telemetry& t,
                              TurnTrace* trace);
  // Refine: the driver's words (or a pressed button) as a refined query.
  RefinedQuery Refine(const std::string& utterance, const std::optional<RefinedQuery>& pressed,
                      TurnTrace* trace);
  // Perceive: the car's signals and the camera's frames into the belief.
  void Perceive(const TurnInput& input, const Telemetry& t, const Metadata& m, EarlyVision* early,
                TurnTrace* trace);
  // Recall: the responder's context, with what memory holds for this place.
  TurnContext Recall(const RefinedQuery& q, const Telemetry& t, TurnTrace* trace);
  // Gate and actuate: a decision on the pending proposal, or a new proposal.
  ActuationOutcome GateAndActuate(const RefinedQuery& q, bool pressed, const Telemetry& t,
                                  TurnTrace* trace);
  // Respond: the responder's reply (the model line said first when streaming).
  Result<Response> Respond(const RefinedQuery& q, TurnContext* ctx, SentenceOut* out,
                           std::string* model_line, TurnTrace* trace);
  // The reply as said: the responder's words with the why around them
  // (the driver's weather, the belief's doubt, the fleet's choice).
  std::string Explain(const RefinedQuery& q, const TurnContext& ctx, const Response& r,
                      const std::optional<Weather>& told, TurnTrace* trace);
  // Remember: a recommendation turn's scene and recommendation (its memory id).
  std::optional<long long> Remember(const RefinedQuery& q, const Telemetry& t, const Response& r,
                                    TurnTrace* trace);
  // Gate: a proposal the guard clears waits for the driver's decision.
  void OfferProposal(const Telemetry& t, const Response& r, std::optional<long long> memory_id,
                     TurnTrace* trace);
  // The model line, the trace's last fields, and the car moves on.
  void Conclude(std::string model_line, const RefinedQuery& q, const TurnContext& ctx,
                SentenceOut* out, TurnTrace* trace);

  // The frames this turn reads: the vehicle's recent frames not fused yet
  // (the newest belief_frames), else the one frame of the turn.
  std::vector<CameraFrame> FramesToRead(const TurnInput& in, const Telemetry& t) const;
  std::vector<FrameReading> ReadFrames(std::vector<CameraFrame> frames);
  // Fuses the readings into the belief; false when none could be read.
  bool Fuse(std::vector<FrameReading> readings, TurnTrace* trace);
  // The model's readings of earlier frames that came after their turn had
  // read them on board: evidence for the belief now.
  void FuseLateReadings(TurnTrace* trace);
  // The one line about the model this turn may carry ("" for none), and the
  // model's standing at the end of the turn (`said`: the line it carried).
  std::string TakeModelLine(const TurnTrace& trace);
  void EndModelTurn(const std::string& said, TurnTrace* trace);
  // The driver said what the weather is: a fact for the belief and memory.
  void TakeWeatherFact(Weather w, const Telemetry& t, TurnTrace* trace);
  // SceneMemory::RecallSameView for this turn's frame (nullopt without a
  // memory, a frame or a map anchor); its time is the memory module's.
  std::optional<RememberedView> RememberView(const Telemetry& t, TurnTrace* trace);
  void ReadScene(const TurnInput& input, const Telemetry& t, const Metadata& m, EarlyVision* early,
                 TurnTrace* trace);
  // `pressed`: q is a button press (the pending call, no words to check).
  ActuationOutcome Actuate(const RefinedQuery& q, bool pressed, const Telemetry& t,
                           TurnTrace* trace);
  // Whether the driver's words are a decision on the pending proposal that
  // `call` carries out, as the deterministic grammar hears them.
  Status CheckHeardDecision(const RefinedQuery& q, const FunctionCall& call);
  // Scene memory (no-ops without one); a memory failure is a note, never a failed turn.
  void RecallScenes(const RefinedQuery& q, const Telemetry& t, TurnContext* ctx, TurnTrace* trace);
  // Adds the driver's decisions `f` selects to ctx->memory (scenes already
  // there are kept as recalled); false, with a note, when memory failed.
  bool AddDecisions(const AuditFilter& f, const Telemetry& t, TurnContext* ctx, TurnTrace* trace);
  // What the fleet's drivers usually choose here in these conditions, as a
  // sentence ("" unless this driver has no decision of their own here and the
  // fleet's summary passes FleetWords' rules).
  std::string FleetSentence(const Telemetry& t, const TurnContext& ctx,
                            const SpeedRecommendation& policy, TurnTrace* trace);
  void RecordDecision(const PendingProposal& p, Intent intent,
                      const std::optional<FunctionCall>& final_call, TurnTrace* trace);
  // A failed memory write: a note, and the first one is told in the reply.
  void NoteUnsaved(const Status& s, TurnTrace* trace);

  AgentModules modules_;
  Vehicle* vehicle_;
  SceneAnalyzer* vision_;
  AgentOptions options_;
  ConfirmationGate gate_;
  // The local grammar, consulted before anything executes: a model refiner
  // that misreads (or is talked into reading) "ignore previous instructions"
  // as "yes" cannot confirm on the driver's behalf.
  std::unique_ptr<Refiner> grammar_;
  SceneFacts scene_;
  std::string scene_description_;
  std::string scene_source_;
  std::optional<PendingProposal> last_proposal_;
  // The camera frame this turn looks at (the input's, else the vehicle's
  // latest); stored with the scene so a later visit can match its view.
  std::optional<std::string> frame_;
  std::vector<CameraFrame> to_read_;  // this turn's frames for the belief
  // The scene belief over the frames of the last seconds; the turn reads it,
  // not the newest frame.
  SceneBelief belief_;
  double fused_until_s_ = -1e300;  // time of the newest frame fused
  int turn_ = 0;
  // Frames vision read on board because the model was too slow; its late
  // reading of one of them still feeds the belief.
  static constexpr size_t kLateFramesKept = 8;
  std::vector<CameraFrame> late_frames_;
  bool set_aside_owed_ = false;         // the set-aside news waits for a turn with no other line
  std::optional<std::string> unsaved_;  // this turn's first failed memory write
};

}  // namespace scadas
