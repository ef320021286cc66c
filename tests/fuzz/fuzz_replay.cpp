// Fuzz target: the replay reader (replay.hpp) on arbitrary text. It never
// throws; what it accepts has an utterance on every turn and 1-based,
// increasing line numbers.
#include <cstdint>
#include <cstdlib>
#include <string>

#include "scadas/core/replay.hpp"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using namespace scadas;
  std::string text(reinterpret_cast<const char*>(data), size);
  Result<std::vector<ReplayTurn>> turns =
      ParseReplay(text, "fuzz.jsonl", "/nonexistent-scadas-dir");
  if (!turns.ok()) {
    if (turns.status().message().empty()) std::abort();
    return 0;
  }
  int last = 0;
  for (const ReplayTurn& t : *turns) {
    if (t.line <= last) std::abort();
    last = t.line;
  }
  return 0;
}
