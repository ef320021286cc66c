// Grammar rule for the functions of the ADAS table asked for by name and
// choice (Intent::kCallFunction rows, see adas_functions.hpp): the row's
// request words name the function, its choice words pick each argument.
#include "refiner_rules.hpp"
#include "scadas/core/adas_functions.hpp"

namespace scadas::grammar {
namespace {

bool HasAnyOf(const Text& t, const std::vector<std::string>& phrases) {
  for (const std::string& p : phrases) {
    if (t.Has(p.c_str())) return true;
  }
  return false;
}

}  // namespace

bool TableFunction(const Text& t, Rule* r) {
  for (const AdasFunctionSpec& f : AdasFunctions()) {
    if (f.intent != Intent::kCallFunction || !HasAnyOf(t, f.request_words)) continue;
    Slots slots;
    slots.function = f.name;
    for (const AdasArgument& a : f.arguments) {
      for (const auto& [value, words] : a.choices) {
        if (HasAnyOf(t, words)) {
          slots.choices[a.name] = value;
          break;
        }
      }
    }
    Result<FunctionCall> call = CallFromSlots(slots);
    if (!call.ok()) {
      r->intent = Intent::kUnknown;
      r->refined = t.plain();
      r->clarification = f.clarify;
      return true;
    }
    r->intent = Intent::kCallFunction;
    r->slots = std::move(slots);
    r->refined = f.refined != nullptr ? f.refined(*call, Units::kImperial) : t.plain();
    return true;
  }
  return false;
}

}  // namespace scadas::grammar
