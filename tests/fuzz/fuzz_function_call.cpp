// Fuzz target: what a model or a peer may send as a function call, and a
// whole Chat Completions response body. Parsing never throws; a call the
// guard accepts is within the road's bounds, whatever the bytes said.
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <nlohmann/json.hpp>
#include <string>

#include "scadas/backends/openai/llm_client.hpp"
#include "scadas/core/function_call.hpp"

namespace {

void CheckGuard(const scadas::FunctionCall& call) {
  using namespace scadas;
  Telemetry urban;
  urban.speed_limit_mph = 45;
  Telemetry unknown_limit;
  for (const Telemetry* t : {&urban, &unknown_limit}) {
    if (!ValidateFunctionCall(call, *t).ok()) continue;
    // Accepted: it must be one of the three functions, within bounds.
    const nlohmann::json& a = call.arguments;
    if (call.name == "set_speed") {
      double v = a.at("speed").get<double>();
      if (!std::isfinite(v) || v < 0 || v > MaxAllowedSpeedMph(*t)) std::abort();
    } else if (call.name == "set_following_distance") {
      double g = a.at("gap").get<double>();
      if (g < 1 || g > 4 || std::floor(g) != g) std::abort();
    } else if (call.name == "set_lane_keeping") {
      if (!a.at("enabled").is_boolean()) std::abort();
    } else {
      std::abort();
    }
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using namespace scadas;
  std::string text(reinterpret_cast<const char*>(data), size);
  nlohmann::json j = nlohmann::json::parse(text, nullptr, /*allow_exceptions=*/false);
  if (!j.is_discarded()) {
    Result<FunctionCall> call = FunctionCallFromJson(j);
    if (call.ok()) CheckGuard(*call);
  }
  Result<ChatResponse> r = ParseChatResponse(text);
  if (r.ok()) {
    for (const FunctionCall& c : r->tool_calls) CheckGuard(c);
  }
  return 0;
}
