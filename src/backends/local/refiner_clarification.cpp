// Reconciling the grammar with the intent classifier (see
// refiner_clarification.hpp).
#include "refiner_clarification.hpp"

#include <cctype>
#include <cmath>
#include <string>
#include <utility>

#include "scadas/backends/local/paraphrase_corpus.hpp"
#include "scadas/core/function_call.hpp"

namespace scadas::grammar {
namespace {

// What a classifier's guess means, for a question back to the driver.
const char* GuessInWords(Intent i) {
  switch (i) {
    case Intent::kRecommendSpeed:
      return "a speed recommendation";
    case Intent::kSetSpeed:
      return "a new set speed";
    case Intent::kAdjustSpeed:
      return "a change of speed";
    case Intent::kSetFollowingDistance:
      return "a different following distance";
    case Intent::kSetLaneKeeping:
      return "lane keeping switched";
    case Intent::kCallFunction:
      return "a change to the car";
    case Intent::kQueryScene:
      return "a description of the road";
    case Intent::kQueryStatus:
      return "your current settings";
    case Intent::kAuditHistory:
      return "what you chose here before";
    case Intent::kConfirm:
      return "to accept the proposal";
    case Intent::kReject:
      return "to leave things as they are";
    case Intent::kModify:
      return "a different value";
    case Intent::kExplain:
      return "the reason for my suggestion";
    case Intent::kUnknown:
      break;
  }
  return "something else";
}

Rule Ask(const Rule& heard, std::string question) {
  Rule r;
  r.intent = Intent::kUnknown;
  r.refined = heard.refined;
  r.clarification = std::move(question);
  return r;
}

// The classifier's guess made into a rule when the grammar found none. A
// guess that would change the car takes its values from the words (a lone
// number, an on or off); when the words do not give them, it asks.
Rule FromGuess(const Text& t, const IntentGuess& g, const RefinerContext& ctx, const Rule& heard) {
  // A change to the car is never guessed for a request about something else.
  if (IsActuating(g.intent) && NamesSomethingElse(t)) return heard;
  Rule r;
  r.intent = g.intent;
  const auto nums = Numbers(t);
  switch (g.intent) {
    case Intent::kRecommendSpeed:
      r.refined = "What speed is safe for this road?";
      return r;
    case Intent::kQueryScene:
      r.slots.topic = "scene";
      r.refined = "Describe the current scene.";
      return r;
    case Intent::kQueryStatus:
      r.slots.topic = "all";
      r.refined = "What are my current driver-assistance settings?";
      return r;
    case Intent::kAuditHistory:
      r.slots.here = true;
      r.refined = "What did I choose here before?";
      return r;
    case Intent::kExplain:
      r.refined = "Explain the last recommendation.";
      return r;
    case Intent::kReject:
      r.refined = "Do not apply the pending proposal.";
      return r;
    case Intent::kConfirm:
      r.refined = "Apply the pending proposal.";
      return r;
    case Intent::kSetLaneKeeping: {
      const bool off =
          t.HasAny({"off", "disable", "stop", "no more", "do not", "quit", "let go", "myself"});
      r.slots.enabled = !off;
      r.refined = off ? "Turn lane keeping off." : "Turn lane keeping on.";
      return r;
    }
    case Intent::kSetSpeed:
    case Intent::kModify:
      if (nums.size() == 1 && (g.intent == Intent::kSetSpeed || ctx.pending_function)) {
        SpokenNumber n = nums.front();
        if (n.unit.empty() && SaysKmh(t)) n.unit = "km/h";
        if (g.intent == Intent::kModify && ctx.pending_function &&
            ParseAdasFunction(*ctx.pending_function) == AdasFunction::kSetFollowingDistance) {
          r.slots.gap = static_cast<int>(std::lround(n.value));
          r.refined =
              "Change the proposal to following distance " + std::to_string(*r.slots.gap) + ".";
          return r;
        }
        r.slots.speed = n.mph();
        if (!n.unit.empty()) r.slots.unit = n.unit;
        r.refined =
            (g.intent == Intent::kModify ? "Change the proposal to " : "Set the speed to ") +
            Mph(*r.slots.speed) + ".";
        return r;
      }
      return Ask(heard, "What speed would you like?");
    case Intent::kAdjustSpeed:
      return Ask(heard, "Do you want to go faster or slower, and by how much?");
    case Intent::kSetFollowingDistance:
      return Ask(heard, "Do you want more or less distance to the car ahead?");
    case Intent::kCallFunction:  // which function and choice come from the words only
    case Intent::kUnknown:
      break;
  }
  return heard;
}

}  // namespace

// Grammar and classifier together. The grammar, written for the phrasings it
// knows, decides; the classifier, which generalises by resemblance, fills in
// when the grammar found nothing, and when the two disagree about something
// that would change the car, the driver is asked instead of guessed for.
Rule Reconcile(const Text& t, Rule grammar, const IntentGuess& guess, const RefinerContext& ctx) {
  if (guess.intent == grammar.intent) return grammar;
  if (grammar.fell_through) return guess.FillsIn() ? FromGuess(t, guess, ctx, grammar) : grammar;
  if (!guess.Confident()) return grammar;
  // A guess of kCallFunction names no function of the table: the grammar
  // reads those by their words, so it is no reason to doubt another reading.
  if (IsActuating(grammar.intent) && guess.intent != Intent::kUnknown &&
      guess.intent != Intent::kCallFunction) {
    std::string heard = grammar.refined;
    if (!heard.empty() && heard.back() == '.') heard.pop_back();
    if (!heard.empty())
      heard[0] = static_cast<char>(std::tolower(static_cast<unsigned char>(heard[0])));
    return Ask(grammar, "Just to be sure: should I " + heard + ", or did you want " +
                            GuessInWords(guess.intent) + "?");
  }
  return grammar;
}

}  // namespace scadas::grammar
