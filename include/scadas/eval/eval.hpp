// The evaluation: the SC-ADAS paper's experiments reproduced beside this
// project's answers (`scadas eval`), and the consistency regression check
// (`scadas eval consistency`).
//
// RunEval measures everything it reports in the run itself: frames are
// rendered, analysed and fed to the policy; sessions run through the agent;
// latency and tokens are taken from the turns' traces. Model latency is
// measured against a fake Chat Completions server on loopback with fixed
// delays (a test double, said so in the report), never a real provider.
// Output: DIR/report.md, DIR/*.csv, DIR/*.png (gnuplot; a missing gnuplot is
// noted in the report and the plots are skipped).
//
// Not thread-safe; one run at a time per output directory.
#pragma once

#include <iosfwd>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "scadas/backends/openai/llm_client.hpp"
#include "scadas/core/speed_policy.hpp"
#include "scadas/core/status.hpp"

namespace scadas {

struct EvalOptions {
  std::string out_dir = "eval-out";
  // Named in the report only: every section runs the backend it measures
  // (section 2 both the local one and the openai one on the recorded sessions).
  std::string backend = "local";
  std::vector<std::string> scenarios = {"highway", "downtown"};
  // Fewer frames and turns, and model delays scaled down 20x: for tests.
  bool quick = false;
  // Only these sections (EvalSectionNames()); empty: all of them but speech.
  std::vector<std::string> sections;
  std::string source_dir;       // the repository (data/sessions); "" = SCADAS_SOURCE_DIR
  std::string realdata_dir;     // photos with LABELS.csv; "" = $SCADAS_REALDATA/images if set
  double text_delay_s = 1.5;    // fake model: every text call
  double vision_delay_s = 8.0;  // fake model: every call with an image
};

// The sections' short names, in report order: speed, revisits, latency,
// model-latency, tokens, vision, adequacy, first-word, speech (speech only
// when named: it synthesises and hears a few thousand utterances).
std::vector<std::string> EvalSectionNames();

struct EvalSummary {
  std::string report_path;
  std::vector<std::string> files;     // everything written, report included
  std::vector<std::string> sections;  // titles of the sections written
  std::vector<std::string> notes;     // what was skipped and why
  double wall_s = 0;
};

// Runs every section, drawing a progress bar on `progress`. A section that
// fails is reported as such in report.md and in summary.notes; a non-ok
// Status only when the output directory cannot be written.
Result<EvalSummary> RunEval(const EvalOptions& options, std::ostream& progress);

// --- Consistency regression ------------------------------------------------

struct ConsistencyOptions {
  // Replay files (DESIGN.md format); each runs on a fresh agent with a
  // virtual vehicle and a fresh temporary scene memory.
  std::vector<std::string> sessions;
  // The policy under test (a changed constant is what the check must catch).
  SpeedPolicyParams policy;
  // Session names in the result are paths relative to this directory.
  std::string base_dir;
  // "local", or "openai": every model call is answered offline from the
  // recorded set in `recordings_dir` (RecordSessions' layout). A request the
  // recording lacks (a prompt, the history or the policy changed) falls back
  // to the local module, and the turn's "fallbacks" say so.
  std::string backend = "local";
  std::string recordings_dir;
  // Also run every session without a scene memory (named "<session> --no-memory").
  bool without_memory_too = false;
};

// {"version": 1, "backend", "sessions": [{"session", "turns": [{"turn", "line",
//  "utterance", "intent", "proposal", "command", "fallbacks"?}]}]}: what each
// turn recommended (the proposal) and commanded, in order; "fallbacks" (openai
// only, when any) names the modules whose model answer was missing or unusable.
Result<nlohmann::json> RunConsistencySessions(const ConsistencyOptions& options);

// Readable differences, one line each, naming the session and turn, e.g.
//   fog_revisits.jsonl turn 5 (line 8 "yes"): proposal set_speed{"speed":30} ->
//   set_speed{"speed":25}
// Empty when `now` matches `baseline`.
std::vector<std::string> DiffConsistency(const nlohmann::json& baseline, const nlohmann::json& now);

// The session set the committed baselines cover: data/sessions/*.jsonl under
// `source_dir`, sorted.
std::vector<std::string> DefaultConsistencySessions(const std::string& source_dir);

// The committed recorded set: data/eval/recorded under `source_dir`.
std::string DefaultRecordingsDir(const std::string& source_dir);

// --- Recording sessions for the openai backend ------------------------------

struct RecordOptions {
  std::vector<std::string> sessions;  // replay files
  // Written as OUT/<session stem>/memory and OUT/<session stem>/no-memory, one
  // JSON file per model call (MakeRecordingLlmClient's format). Each of those
  // directories is emptied of earlier calls first.
  std::string out_dir;
  // true: the scripted fake model (a test double, not an LLM) behind a Chat
  // Completions server on loopback, over real HTTP; false: `config`, a real
  // endpoint.
  bool fake_model = true;
  LlmConfig config;
  // Real response envelopes for the fake model (chat_default.response.json,
  // chat_functions_tool_calls.response.json); "" or absent: minimal ones.
  std::string envelopes_dir;
  SpeedPolicyParams policy;
};

struct RecordSummary {
  int runs = 0;   // session x memory mode
  int calls = 0;  // model calls recorded
  bool real_envelopes = false;
  // "session turn N: module: why" for every model answer that was refused
  // (the guard at work, e.g. a call above the road's limit) or missing; they
  // are recorded as they happened and the baseline pins them.
  std::vector<std::string> fallbacks;
};

// Runs every session with and without a scene memory on the openai backend,
// recording every model call. Calls the model for real (or the fake one):
// not for tests that must stay offline, except with fake_model.
Result<RecordSummary> RecordSessions(const RecordOptions& options);

}  // namespace scadas
