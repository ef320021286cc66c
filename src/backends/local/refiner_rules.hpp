// The local refiner's grammar rules, one recogniser per request kind. Each
// returns true and fills *r when it matches; Classify (refiner_grammar.cpp)
// tries them in order, the most specific first.
//
// Private to scadas_backend_local.
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "refiner_text.hpp"
#include "scadas/core/metadata.hpp"
#include "scadas/core/refiner.hpp"

namespace scadas::grammar {

struct Rule {
  Intent intent;
  Slots slots;
  std::string refined;
  std::optional<std::string> clarification;
  bool fell_through = false;  // no rule matched: the generic "what would you like?"
};

// The grammar's reading of one utterance: the first rule that matches decides.
Rule Classify(const Text& t, const RefinerContext& ctx);

// --- decisions on a pending proposal (refiner_decision_rules.cpp) ---
bool IsRejection(const Text& t);
bool IsConfirmation(const Text& t);
// "no make it 35" while a proposal waits: a new value for it.
bool Modify(const Text& t, const std::vector<SpokenNumber>& nums,
            const std::optional<std::string>& pending, Rule* r);

// --- lane keeping (refiner_lane_keeping_rule.cpp) ---
bool AboutLaneKeeping(const Text& t);
bool LaneKeeping(const Text& t, Rule* r);

// --- functions of the ADAS table asked for by name (refiner_function_rule.cpp) ---
bool TableFunction(const Text& t, Rule* r);

// --- following distance (refiner_gap_rule.cpp) ---
bool FollowingDistance(const Text& t, const std::vector<SpokenNumber>& nums, Rule* r);

// --- speed requests (refiner_speed_rules.cpp) ---
bool RecommendSpeed(const Text& t, const std::vector<SpokenNumber>& nums, Rule* r);
bool AdjustSpeed(const Text& t, const std::vector<SpokenNumber>& nums, Rule* r);
bool SetSpeed(const Text& t, const std::vector<SpokenNumber>& nums, bool pending, Rule* r);

// How a number is said decides whether it is a step or a target: "add 10
// mph", "take 5 off", "10 more", "by 5" are steps; "to 40", "say 30",
// "around 55" are targets. Without either the number reads as a step
// ("slow down 10"), as it always has.
enum class NumberRole { kNone, kStepUp, kStepDown, kStep, kTarget };

NumberRole RoleOfNumber(const Text& t);

// --- questions: history, explanation, settings, scene (refiner_query_rules.cpp) ---
bool Audit(const Text& t, Rule* r);
bool Explain(const Text& t, Rule* r);
bool SettingQuestion(const Text& t, Rule* r);
bool QueryStatus(const Text& t, Rule* r);
bool QueryScene(const Text& t, Rule* r);

}  // namespace scadas::grammar
