// Fuzz target: the utterance parser (NormalizeUtterance and the local
// refiner) on arbitrary bytes. The refiner must answer every text (odd text
// is kUnknown with a clarification, never a failure), and a speed it reads
// must be a finite number the guard can judge.
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <nlohmann/json.hpp>
#include <string>

#include "scadas/backends/local/local_modules.hpp"
#include "scadas/core/refiner.hpp"
#include "scadas/core/utterance.hpp"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using namespace scadas;
  if (size == 0) return 0;
  // The first byte picks the conversation state the text is read in.
  const uint8_t mode = data[0];
  std::string text(reinterpret_cast<const char*>(data) + 1, size - 1);
  static const char* const kPending[] = {"set_speed", "set_following_distance", "set_lane_keeping"};
  RefinerContext ctx;
  if (mode & 1) ctx.pending_function = kPending[(mode >> 1) % 3];
  ctx.metric_units = (mode & 8) != 0;

  (void)NormalizeUtterance(text);
  (void)LooksSceneRelated(text);
  static std::unique_ptr<Refiner> refiner = MakeLocalRefiner();
  Result<RefinedQuery> q = refiner->Refine(text, ctx);
  if (!q.ok()) std::abort();  // the contract: never fails on odd text
  const Slots& s = q->metadata.slots;
  if (s.speed && !std::isfinite(*s.speed)) std::abort();
  if (s.delta && !std::isfinite(*s.delta)) std::abort();
  // Metadata survives its own JSON form (what an LLM refiner must send back).
  nlohmann::json j = q->metadata;
  Metadata back;
  if (!MetadataFromJson(j, &back).ok()) std::abort();
  return 0;
}
