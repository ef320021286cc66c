// The local backend's refiner: a small grammar over normalised speech
// (refiner_rules.hpp), reconciled with the intent classifier
// (refiner_clarification.hpp), and the modules each intent needs.
#include <string>

#include "refiner_clarification.hpp"
#include "refiner_rules.hpp"
#include "refiner_text.hpp"
#include "scadas/backends/local/intent_classifier.hpp"
#include "scadas/backends/local/local_modules.hpp"
#include "scadas/core/refiner.hpp"
#include "scadas/core/utterance.hpp"

namespace scadas {
namespace {

using grammar::Classify;
using grammar::kMphPerKmh;
using grammar::Reconcile;
using grammar::RepairSlips;
using grammar::Rule;
using grammar::StripOpeners;
using grammar::Text;

void SetFlags(Metadata* m) {
  switch (m->intent) {
    case Intent::kRecommendSpeed:
      m->sensing_required = m->vision_required = m->memory_required = true;
      break;
    case Intent::kQueryScene:
      m->sensing_required = m->vision_required = true;
      break;
    case Intent::kSetSpeed:
    case Intent::kAdjustSpeed:
    case Intent::kSetFollowingDistance:
    case Intent::kSetLaneKeeping:
    case Intent::kCallFunction:
      m->sensing_required = m->actuation_required = true;
      break;
    case Intent::kConfirm:
    case Intent::kModify:
      m->sensing_required = m->actuation_required = m->memory_required = true;
      break;
    case Intent::kReject:
      m->memory_required = true;
      break;
    case Intent::kQueryStatus:
      m->sensing_required = true;
      break;
    case Intent::kAuditHistory:
      m->memory_required = true;
      m->sensing_required = m->slots.here;
      break;
    case Intent::kExplain:
    case Intent::kUnknown:
      break;
  }
}

class LocalRefiner final : public Refiner {
 public:
  Result<RefinedQuery> Refine(std::string_view utterance, const RefinerContext& ctx) override {
    Text t(StripOpeners(RepairSlips(NormalizeUtterance(utterance))));
    Rule rule =
        Reconcile(t, Classify(t, ctx),
                  IntentClassifier::Default().Classify(utterance, ctx.pending_function), ctx);
    RefinedQuery q;
    q.utterance = std::string(utterance);
    q.refined = rule.refined;
    q.metadata.intent = rule.intent;
    q.metadata.slots = rule.slots;
    q.metadata.clarification = rule.clarification;
    Slots& s = q.metadata.slots;
    if (ctx.metric_units && !s.unit) {
      // The driver speaks in the units the car shows.
      if (s.speed) s.speed = *s.speed * kMphPerKmh;
      if (s.delta) s.delta = *s.delta * kMphPerKmh;
      if (s.speed || s.delta) s.unit = "km/h";
    }
    SetFlags(&q.metadata);
    return q;
  }
};

}  // namespace

std::unique_ptr<Refiner> MakeLocalRefiner() {
  // The classifier is trained from the embedded corpus on first use (about
  // 0.1 s): do it now, at start-up, not in the driver's first turn.
  IntentClassifier::Default();
  return std::make_unique<LocalRefiner>();
}

bool LooksSceneRelated(std::string_view utterance) {
  Text t(NormalizeUtterance(utterance));
  return t.HasAny({"safe", "recommend", "suggest", "how fast should", "good speed",
                   "what speed should", "weather", "fog", "foggy", "rain", "raining", "visibility",
                   "see", "road ahead", "conditions", "traffic", "pedestrians", "describe",
                   "ahead"});
}

}  // namespace scadas
