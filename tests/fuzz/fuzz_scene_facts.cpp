// Fuzz target: the SceneFacts, Telemetry and Metadata JSON readers (a vision
// model's answer, a replay line, an LLM refiner's answer). They never throw;
// what they accept is within the documented ranges and describable.
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <nlohmann/json.hpp>
#include <string>

#include "scadas/core/refiner.hpp"
#include "scadas/core/scene.hpp"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using namespace scadas;
  nlohmann::json j = nlohmann::json::parse(data, data + size, nullptr, /*allow_exceptions=*/false);
  if (j.is_discarded()) return 0;
  SceneFacts f;
  if (SceneFactsFromJson(j, &f).ok()) {
    if (f.visibility_m && (!std::isfinite(*f.visibility_m) || *f.visibility_m < 0)) std::abort();
    (void)Describe(f);
    nlohmann::json back = f;
    SceneFacts again;
    if (!SceneFactsFromJson(back, &again).ok() || !(again == f)) std::abort();
  }
  Telemetry t;
  if (TelemetryFromJson(j, &t).ok()) {
    if (!std::isfinite(t.speed_mph) || t.gap < 1 || t.gap > 4) std::abort();
    nlohmann::json back = t;
    (void)back.dump();
  }
  Metadata m;
  if (MetadataFromJson(j, &m).ok()) {
    nlohmann::json back = m;
    (void)back.dump();
  }
  return 0;
}
