// What one module's work cost: model calls and tokens, and whether its
// answer came from the local fallback instead of the model, and why.
#pragma once

#include <optional>
#include <string>
#include <string_view>

namespace scadas {

// Why the local module answered instead of the model: the agent decides what
// to tell the driver by switching on this, never by reading the words.
enum class FallbackReason {
  kUnreachable,  // the server did not answer at all (down, refused the connection)
  kTooSlow,      // no answer within the turn's deadline (or still busy with a late one)
  kUnusable,     // it answered, and the guard refused the answer (malformed, nonsense, wrong)
  kNoTools,      // the server takes no tools: decided on board from now on
  kNoImages,     // the server takes no images: read on board from now on
  kSetAside,     // the model is set aside after failing turns: not asked
};

std::string_view ToString(FallbackReason r);

struct ModuleFallback {
  FallbackReason reason = FallbackReason::kUnusable;
  std::string detail;  // in words the trace and the log can show
};

struct ModuleUsage {
  int calls = 0;       // model calls made (0 for the local backend or a cache hit)
  int tokens_in = 0;   // prompt tokens as the server reported them (estimated if it did not)
  int tokens_out = 0;  // completion tokens
  // Set when the model's answer was not used and the local module answered.
  std::optional<ModuleFallback> fallback;
};

}  // namespace scadas
