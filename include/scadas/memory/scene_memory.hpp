// SceneMemory: every scene the agent looked at, what it recommended there and
// what the driver decided, kept across sessions.
//
// SQLite (WAL) on disk is the source of truth; a faiss index of the scene
// embeddings, saved beside the database, is a cache that Open() checks
// against SQLite and rebuilds when it is missing, stale or unreadable. Both
// libraries stay behind this interface: nothing here names a sqlite, faiss or
// OpenCV type.
//
//   SceneMemoryOptions options;
//   Result<std::unique_ptr<SceneMemory>> memory = SceneMemory::Open(options, path);
//   if (!memory.ok()) ... memory.status().message() says what to do ...
//
// Errors: every fallible call returns a Status / Result. A file that is not a
// scadas memory database (or is corrupt) is reported by Open() as
// kInvalidArgument naming the file, and the file is left untouched. A
// read-only file or directory is kFailedPrecondition; a full disk is kIOError
// saying so. A failed write changes nothing already stored.
//
// Thread safety: one SceneMemory may be used from one thread at a time (the
// agent runs one turn at a time). Two processes may open the same file; SQLite
// serialises their writes, and each process's index catches up on its next
// Open().
#pragma once

#include <functional>
#include <memory>
#include <nlohmann/json_fwd.hpp>
#include <optional>
#include <string>
#include <vector>

#include "scadas/core/function_call.hpp"
#include "scadas/core/memory_hit.hpp"
#include "scadas/core/scene.hpp"
#include "scadas/core/status.hpp"
#include "scadas/memory/memory_outbox.hpp"

namespace scadas {

// Bumped whenever EmbedScene's layout or weights change; rows embedded with
// another version are re-embedded (from their stored facts and image
// descriptor) and the index rebuilt on the next Open().
inline constexpr int kEmbeddingVersion = 1;
// Bumped whenever the image descriptor changes (it cannot be recomputed
// without the frame, so stale descriptors are dropped from the embedding).
inline constexpr int kImageDescriptorVersion = 1;
// The SQLite schema version (PRAGMA user_version). Open() migrates every
// older version, from 1 on, inside one transaction.
inline constexpr int kSceneMemorySchemaVersion = 6;

// Below this many rows the index is exact (faiss IndexFlatIP, whose scan grows
// with the rows); at or above it, approximate (HNSW), whose queries grow with
// log(rows) (README: recall@10 0.98 at 1M rows on the bench's scenes).
inline constexpr long long kHnswRowThreshold = 50'000;

// The revisit rule's similarity bar (cosine of the embeddings). Scenes of the
// same place and facts whose frames differ by sensor noise and a few pixels of
// shift score above 0.95; a change of weather scores below 0.75
// (scene_memory_test pins both), so 0.90 separates them with margin.
inline constexpr double kRevisitMinSimilarity = 0.90;
// The map anchor: two scenes are at the same place when they are on the same
// edge within this distance along it. Positions are also stored in buckets of
// kPositionBucketM for the anchor lookup.
inline constexpr double kSamePlaceRadiusM = 25;
inline constexpr double kPositionBucketM = 50;
// Same conditions: same road type, weather and light, and visibility within
// this factor of each other (vision estimates of one fog bank wander).
inline constexpr double kSameVisibilityFactor = 1.5;

// What the agent saw at one moment: the map anchor, the facts, the frame.
struct SceneObservation {
  Telemetry telemetry;  // edge / lane / pos_m are the map anchor
  SceneFacts facts;
  std::string description;
  std::optional<std::string> frame;  // encoded camera image (JPEG/PNG), if any
  std::string session;
  std::string route;
};

// A stored scene whose frame showed the conditions this frame shows, at this
// place: its facts stand in for a vision call (see RecallSameView).
struct RememberedView {
  long long scene_id = 0;
  std::string when;  // ISO-8601 UTC of the stored scene
  SceneFacts facts;
  std::string description;
  double distance = 0;  // view distance, <= 1 (0: identical signatures)
};

enum class DriverDecision { kAccepted, kRejected, kModified };
std::string_view ToString(DriverDecision d);

// One row of the driver's history, as `scadas memory audit` prints it.
struct AuditEntry {
  long long scene_id = 0;
  std::string driver;  // whose row it is (Audit returns only options.driver's)
  long long recommendation_id = 0;
  std::string when;  // ISO-8601 UTC
  std::string session;
  std::string edge;
  int lane = 0;
  double pos_m = 0;
  SceneFacts facts;
  std::optional<double> recommended_mph;
  std::string decision;             // "accepted", "rejected", "modified" or ""
  std::optional<double> final_mph;  // the value the driver ended with
  bool executed = false;            // a command ran and the vehicle acked it
};

// One audit row as JSON, as `scadas memory audit --json` and the server's
// /api/memory/audit give it (null for absent speeds).
void to_json(nlohmann::json& j, const AuditEntry& e);

struct AuditFilter {
  std::optional<Weather> weather;
  std::optional<RoadType> road;
  std::optional<std::string> since;  // ISO-8601 UTC (a prefix such as "2026-12-01" works)
  std::optional<std::string> edge;   // only scenes on this map edge (a road)
  bool decided_only = false;         // only rows with a driver decision
  int limit = 1000;
};

struct MemoryStats {
  long long scenes = 0;
  long long recommendations = 0;
  long long confirmations = 0;
  long long commands = 0;
  long long drivers = 0;         // distinct drivers with a stored scene
  std::string vehicle_id;        // the database's vehicle id (rows default to it)
  long long outbox_pending = 0;  // outbox rows after the lowest replication cursor (0: no target)
  std::string index_kind;        // "flat" or "hnsw"
  long long index_rows = 0;
  long long db_bytes = 0;     // database + WAL on disk
  long long index_bytes = 0;  // the saved index file
  std::string last_rebuild;   // ISO-8601 UTC, "" if never
  double last_rebuild_ms = 0;
  std::string last_rebuild_reason;
  int schema_version = 0;
  int embedding_version = 0;
  std::string path;
  std::string index_path;
};

struct SceneMemoryOptions {
  bool create_if_missing = true;
  bool read_only = false;  // no writes; the index is built in memory only
  // Index kind switch (see kHnswRowThreshold); tests lower it.
  long long hnsw_threshold = kHnswRowThreshold;
  // Test seam for a full disk: caps the database at this many pages (0: no cap).
  long long max_page_count = 0;
  // Stamped on scenes whose observation names no session (the CLI passes
  // e.g. "replay revisit.jsonl 2026-12-12T10:00:00Z").
  std::string session;
  // Test seam for the clock: ISO-8601 UTC time to stamp rows with ("" = now).
  std::string fixed_time;
  // Who is at the wheel: every row written is theirs, and Recall,
  // RecallSameView and Audit answer for them alone (another driver's scenes
  // are never returned). 1-64 of [A-Za-z0-9_.-] (the CLI checks).
  std::string driver = kDefaultDriver;
  // The vehicle rows are stamped with; "" is the database's own vehicle id
  // (random when the database is created, unless this names one then).
  std::string vehicle;
};

class SceneMemory {
 public:
  // Opens (and, with create_if_missing, creates) the database at `path`,
  // migrates its schema, and loads or rebuilds the index at IndexPathFor(path).
  // The caller owns the returned object; destroying it saves the index.
  static Result<std::unique_ptr<SceneMemory>> Open(const SceneMemoryOptions& options,
                                                   const std::string& path);

  SceneMemory() = default;
  SceneMemory(const SceneMemory&) = delete;
  SceneMemory& operator=(const SceneMemory&) = delete;
  virtual ~SceneMemory() = default;

  // Stores a scene (embedding computed here) and returns its id.
  virtual Result<long long> RecordScene(const SceneObservation& scene) = 0;
  // Stores what was recommended for scene `scene_id` (a set_speed proposal,
  // or the recommended value when nothing was proposed) and returns its id.
  virtual Result<long long> RecordRecommendation(long long scene_id,
                                                 std::optional<FunctionCall> proposal,
                                                 std::optional<double> speed_mph,
                                                 const std::string& reason) = 0;
  // The driver's decision on a recommendation; `final_mph` is the value they
  // ended with (accepted / modified). Committed with synchronous=FULL: once
  // this returns ok the decision survives a crash or power cut.
  virtual Status RecordDecision(long long recommendation_id, DriverDecision decision,
                                std::optional<double> final_mph) = 0;
  // A command sent to the vehicle, and whether it was acknowledged. Full sync.
  virtual Status RecordCommand(std::optional<long long> recommendation_id,
                               const CommandResult& command) = 0;

  // Past scenes like `now`, best first: scenes at the same place (map anchor)
  // are always looked up, the rest come from the index; at most k.
  // same_place / same_conditions / similarity are filled in.
  virtual Result<std::vector<MemoryHit>> Recall(const SceneObservation& now, int k) = 0;

  // The newest stored scene on the same edge within kSamePlaceRadiusM of
  // `at` (and in the same lane) whose frame's view signature matches
  // `frame`'s: same light, weather and fog density as far as global image
  // statistics tell (memory/view_signature.cpp gives the measured error
  // rates). nullopt when there is none, or the frame does not decode. This
  // is what lets a revisit skip the vision call.
  virtual Result<std::optional<RememberedView>> RecallSameView(const Telemetry& at,
                                                               const std::string& frame) = 0;

  // The driver's history, newest first.
  virtual Result<std::vector<AuditEntry>> Audit(const AuditFilter& filter) = 0;

  // What the fleet knows about `at`'s place (its edge and position bucket)
  // in `facts`' weather and light, as the replicator last stored it; nullopt
  // when it knows nothing there (or fewer than k drivers chose there).
  virtual Result<std::optional<FleetPlaceSummary>> FleetSummaryAt(const Telemetry& at,
                                                                  const SceneFacts& facts) = 0;

  virtual Result<MemoryStats> Stats() = 0;

  // Rebuilds the index from SQLite (re-embedding rows of an older embedding
  // version) and saves it.
  virtual Status RebuildIndex() = 0;

  // Saves the index beside the database now (also done on destruction).
  virtual Status SaveIndex() = 0;
};

// The index file kept beside a database: "<path>.faiss".
std::string IndexPathFor(const std::string& db_path);

// $XDG_DATA_HOME/scadas/memory.db, else ~/.local/share/scadas/memory.db.
std::string DefaultMemoryPath();

// The embedding: SceneFacts (one-hot road type, weather, light, traffic;
// log visibility) joined with the image descriptor of `frame` when there is
// one (colour thumbnail, colour histogram, edge orientation histogram),
// L2-normalised. An undecodable frame is treated as no frame.
std::vector<float> EmbedScene(const SceneFacts& facts, const std::optional<std::string>& frame);
int EmbeddingDim();

// Cosine similarity of two embeddings of this version.
double Similarity(const std::vector<float>& a, const std::vector<float>& b);

// True when a and b are the same conditions in the revisit rule's sense
// (inline: the agent uses it without linking the memory library).
inline bool SameConditions(const SceneFacts& a, const SceneFacts& b) {
  if (a.road_type != b.road_type || a.weather != b.weather || a.light != b.light) return false;
  if (a.visibility_m.has_value() != b.visibility_m.has_value()) return false;
  if (a.visibility_m && b.visibility_m) {
    double lo = *a.visibility_m < *b.visibility_m ? *a.visibility_m : *b.visibility_m;
    double hi = *a.visibility_m < *b.visibility_m ? *b.visibility_m : *a.visibility_m;
    if (lo <= 0 || hi / lo > kSameVisibilityFactor) return false;
  }
  return true;
}

// `scadas memory bench`: rows inserted into a fresh database under `dir`,
// then queries against it.
struct MemoryBenchOptions {
  long long rows = 10'000;
  int queries = 1000;
  std::string dir;    // a scratch directory; the database is deleted afterwards
  bool keep = false;  // keep dir/bench.db (e.g. to time `memory rebuild-index` on it)
  // Told what the bench is doing, for a progress line (a 1M run takes
  // minutes): `phase` is "inserting rows", "building the index", "querying"
  // or "checking recall"; done / total count its units (total 0: none).
  std::function<void(const std::string& phase, long long done, long long total)> progress;
};
struct MemoryBenchResult {
  long long rows = 0;
  double insert_per_s = 0;
  double index_build_s = 0;
  double p50_ms = 0;  // wall time of a query: Recall() for a turn whose frame is described
  double p99_ms = 0;
  double p99_cpu_ms = 0;    // CPU time of a query: the same without other processes' share
  double frame_ms = 0;      // median time of describing the turn's frame (once a turn)
  double turn_p99_ms = 0;   // wall time of both: describing the frame, then the query
  double recall_at_10 = 0;  // index top-10 against exact search
  double rss_mb = 0;
  double rss_file_mb = 0;  // of rss_mb, the memory-mapped database (page cache, shared)
  std::string index;
};
Result<MemoryBenchResult> RunMemoryBench(const MemoryBenchOptions& options);

}  // namespace scadas
