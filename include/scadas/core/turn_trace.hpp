// TurnTrace: the record of one turn, what `--json` prints and evaluation reads.
#pragma once

#include <map>
#include <nlohmann/json_fwd.hpp>
#include <optional>
#include <string>
#include <vector>

#include "scadas/core/belief_snapshot.hpp"
#include "scadas/core/function_call.hpp"
#include "scadas/core/memory_hit.hpp"
#include "scadas/core/metadata.hpp"
#include "scadas/core/model_health.hpp"
#include "scadas/core/module_usage.hpp"
#include "scadas/core/scene.hpp"

namespace scadas {

struct ModuleTiming {
  double ms = 0;
  int tokens_in = 0;
  int tokens_out = 0;
  int calls = 0;  // model calls (0 on the local backend)
  // Model answers not used (malformed, refused, or not doing the turn's
  // job): the local module answered instead.
  int fallbacks = 0;
};

struct TurnTrace {
  int turn = 0;
  std::string utterance;
  // The recogniser's confidence in the words when they were spoken (null: typed).
  std::optional<double> heard_confidence;
  std::string refined;
  Metadata metadata;
  Telemetry telemetry;
  std::optional<SceneFacts> scene;  // null when nothing about the road is known
  std::string scene_description;
  std::string scene_source;  // "replay", "vision", "memory" or ""
  bool scene_read = false;   // this turn read the scene; false: an earlier turn's carried over
  // What the scene rests on: the belief's probabilities, visibility interval,
  // frames and seconds (null before any scene was read).
  std::optional<BeliefSnapshot> belief;
  // A recommendation's facts as the policy planned for them (the worst plausible).
  std::optional<SceneFacts> planned_scene;
  std::vector<MemoryHit> memory;
  std::string response;
  std::optional<FunctionCall> proposal;
  std::optional<CommandResult> command;
  std::string service;  // conversational | conversational_adas | scene_aware
  std::map<std::string, ModuleTiming> modules;
  std::string backend = "local";
  std::vector<std::string> notes;  // fallbacks and refusals worth logging
  bool fell_back = false;          // a model answer was unusable; the local backend answered
  // Why each module's model answer was not used, in the order they fell back
  // (the words are in `notes`).
  struct Fallback {
    std::string module;
    FallbackReason reason;
  };
  std::vector<Fallback> fallbacks;
  // The model's standing after this turn (null on the local backend).
  std::optional<ModelHealthReport> model;
  // With TurnInput::on_sentence: when the first sentence was passed on (ms
  // from the turn's start) and how many went out while the reply streamed.
  std::optional<double> first_sentence_ms;
  int streamed_sentences = 0;
  int llm_calls() const;
};

void to_json(nlohmann::json& j, const TurnTrace& t);

// The paper's service types from the turn's metadata.
std::string ServiceType(const Metadata& m);

}  // namespace scadas
