// What one module's work cost: model calls and tokens, and whether its
// answer came from the local fallback instead of the model.
#pragma once

#include <optional>
#include <string>

namespace scadas {

struct ModuleUsage {
  int calls = 0;       // model calls made (0 for the local backend or a cache hit)
  int tokens_in = 0;   // prompt tokens as the server reported them (estimated if it did not)
  int tokens_out = 0;  // completion tokens
  // Set when the model's answer was unusable and the local module answered:
  // why, in words the trace and the log can show.
  std::optional<std::string> fallback;
};

}  // namespace scadas
