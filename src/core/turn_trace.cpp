#include "scadas/core/turn_trace.hpp"

#include <cmath>
#include <nlohmann/json.hpp>

#include "scadas/core/road_conditions.hpp"

namespace scadas {

std::string ServiceType(const Metadata& m) {
  if (m.vision_required) return "scene_aware";
  if (m.actuation_required) return "conversational_adas";
  return "conversational";
}

void to_json(nlohmann::json& j, const MemoryHit& h) {
  j = nlohmann::json{{"scene_id", h.scene_id},
                     {"similarity", std::round(h.similarity * 1000) / 1000},
                     {"when", h.when},
                     {"decision", h.decision},
                     {"same_place", h.same_place},
                     {"same_conditions", h.same_conditions},
                     {"weather", ToString(h.facts.weather)}};
  j["confirmed_speed_mph"] =
      h.confirmed_speed_mph ? nlohmann::json(*h.confirmed_speed_mph) : nlohmann::json();
  if (h.recommended_speed_mph) j["recommended_speed_mph"] = *h.recommended_speed_mph;
  if (h.road_offset_m) j["road_offset_m"] = std::round(*h.road_offset_m * 10) / 10;
}

int TurnTrace::llm_calls() const {
  int n = 0;
  for (const auto& [name, m] : modules) n += m.calls;
  return n;
}

void to_json(nlohmann::json& j, const TurnTrace& t) {
  nlohmann::json modules = nlohmann::json::object();
  for (const auto& [name, m] : t.modules) {
    modules[name] = {{"ms", std::round(m.ms * 1000) / 1000},
                     {"tokens_in", m.tokens_in},
                     {"tokens_out", m.tokens_out},
                     {"calls", m.calls},
                     {"fallbacks", m.fallbacks}};
  }
  nlohmann::json context = {{"telemetry", t.telemetry}, {"memory", t.memory}};
  context["scene"] = t.scene ? nlohmann::json(*t.scene) : nlohmann::json();
  if (!t.scene_description.empty()) context["description"] = t.scene_description;
  if (!t.scene_source.empty()) context["scene_source"] = t.scene_source;
  context["scene_read"] = t.scene_read;
  if (t.belief) context["belief"] = *t.belief;
  if (t.planned_scene) context["planned_scene"] = *t.planned_scene;
  j = nlohmann::json{{"turn", t.turn},       {"utterance", t.utterance},
                     {"refined", t.refined}, {"metadata", t.metadata},
                     {"context", context},   {"response", t.response},
                     {"service", t.service}, {"modules", modules},
                     {"backend", t.backend}, {"llm_calls", t.llm_calls()}};
  j["proposal"] = t.proposal ? nlohmann::json(*t.proposal) : nlohmann::json();
  j["command"] = t.command ? nlohmann::json(*t.command) : nlohmann::json();
  if (!t.notes.empty()) j["notes"] = t.notes;
  if (t.heard_confidence) j["heard_confidence"] = std::round(*t.heard_confidence * 1000) / 1000;
  if (t.fell_back) j["fell_back"] = true;
  for (const TurnTrace::Fallback& f : t.fallbacks)
    j["fallback_reasons"].push_back({{"module", f.module}, {"reason", ToString(f.reason)}});
  if (t.model) j["model"] = *t.model;
  if (t.first_sentence_ms) {
    j["first_sentence_ms"] = std::round(*t.first_sentence_ms * 10) / 10;
    j["streamed_sentences"] = t.streamed_sentences;
  }
}

void to_json(nlohmann::json& j, const WeatherProbabilities& w) {
  j = nlohmann::json::object();
  for (const WeatherRow& r : WeatherTable()) j[std::string(r.word)] = w.p[r.index];
}

void to_json(nlohmann::json& j, const BeliefSnapshot& s) {
  j = {{"weather_p", s.weather}, {"weather", ToString(s.weather_call)},
       {"p_night", s.p_night},   {"light", ToString(s.light)},
       {"frames", s.frames},     {"span_s", s.span_s},
       {"resets", s.resets},     {"source", s.source}};
  nlohmann::json vis = nullptr;
  if (s.visibility_mid_m) {
    vis = {{"low_m", *s.visibility_low_m},
           {"mid_m", *s.visibility_mid_m},
           {"high_m", *s.visibility_high_m}};
  }
  j["visibility_m"] = vis;
  if (!s.last_reset.empty()) j["last_reset"] = s.last_reset;
  if (s.driver_weather) j["driver_said"] = ToString(*s.driver_weather);
  j["assumes_wet"] = s.assumes_wet;
  // How the camera and the car's signals were weighed.
  j["camera_weather_p"] = s.camera_weather;
  nlohmann::json signals = nlohmann::json::object();
  AddSignalsJson(s.signals, &signals);
  j["signals"] = signals;
  j["signals_likelihood"] =
      s.signals_likelihood ? nlohmann::json(*s.signals_likelihood) : nlohmann::json();
}

}  // namespace scadas
