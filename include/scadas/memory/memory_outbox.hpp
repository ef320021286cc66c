// MemoryOutbox: the car's side of fleet replication (issue 18).
//
// Every row SceneMemory stores (a scene, a recommendation, a decision, a
// command) is also appended, in the same SQLite transaction, to the outbox
// table of the same database. The outbox is append-only; a replicator (the
// fleet module) reads it in order, upserts each row into the fleet database
// keyed by (vehicle, seq), and then records how far it got. A crash between
// the two only re-sends rows the fleet already has, and the fleet ignores
// them, so nothing is lost and nothing is doubled.
//
// The replicator also pulls down what the fleet knows about the places on
// the car's route (FleetPlaceSummary) and stores it here, so a turn reads it
// from the local file and never waits on the network.
//
// MemoryOutbox opens its own SQLite connection (no faiss index), so the
// replicator's thread never shares a connection with the agent's turn. The
// fleet's InMemorySource is the same interface over a vector (tests, bench).
//
// Payloads are JSON objects, self-contained so the fleet needs no joins:
//   scene:          driver, vehicle, time, route, edge, lane, pos_m, pos_bucket,
//                   road_type, weather, visibility_m (or null), traffic, light
//   recommendation: driver, vehicle, time, scene_id, edge, lane, pos_m,
//                   pos_bucket, road_type, weather, visibility_m, light,
//                   function (or null), arguments (object or null),
//                   speed_mph (or null), reason
//   decision:       driver, vehicle, time, recommendation_id, scene_id, edge,
//                   lane, pos_m, pos_bucket, road_type, weather, visibility_m,
//                   light, recommended_mph (or null), decision ("accepted",
//                   "rejected", "modified"), final_mph (or null)
//   command:        driver, vehicle, time, recommendation_id (or null),
//                   function, arguments (object), ok (bool), error
// Scene descriptions, session names and frames are not replicated: they stay
// in the car.
#pragma once

#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "scadas/core/scene.hpp"
#include "scadas/core/status.hpp"

namespace scadas {

// The driver and vehicle a database's new rows belong to when none is given:
// rows written before drivers existed (schema version 4 and older) belong to
// kDefaultDriver. A database gets a random vehicle id when it is created
// (kept in its meta table), unless one is given.
inline constexpr const char* kDefaultDriver = "default";

enum class OutboxKind { kScene, kRecommendation, kDecision, kCommand };
std::string_view ToString(OutboxKind kind);  // "scene", "recommendation", ...

struct OutboxRow {
  long long seq = 0;  // increasing, from 1; the fleet's key is (vehicle, seq)
  OutboxKind kind = OutboxKind::kScene;
  long long local_id = 0;  // the row's id in its own table (scenes.id, ...)
  std::string vehicle;
  std::string driver;
  std::string payload;  // JSON object, see above
};

// What the fleet knows about one place in one set of conditions: the
// choices of at least k distinct drivers (the fleet never sends fewer).
// Never a choice of this car's driver presented as theirs: it is kept in its
// own table and only ever quoted as "drivers here ... usually choose".
struct FleetPlaceSummary {
  std::string edge;
  long long pos_bucket = 0;  // floor(pos_m / kPositionBucketM)
  Weather weather = Weather::kClear;
  Light light = Light::kDay;
  int drivers = 0;  // distinct drivers whose latest choice here is counted
  double median_mph = 0;
  double p25_mph = 0;
  double p75_mph = 0;
  std::string updated;  // ISO-8601 UTC when the fleet computed it
};

class MemoryOutbox {
 public:
  // Opens the outbox of the memory database at `path` (which SceneMemory
  // created and migrated; kFailedPrecondition if it has no outbox yet).
  static Result<std::unique_ptr<MemoryOutbox>> Open(const std::string& path);

  MemoryOutbox() = default;
  MemoryOutbox(const MemoryOutbox&) = delete;
  MemoryOutbox& operator=(const MemoryOutbox&) = delete;
  virtual ~MemoryOutbox() = default;

  // Up to `limit` rows with seq > after_seq, in seq order.
  virtual Result<std::vector<OutboxRow>> Read(long long after_seq, int limit) = 0;
  // The last seq `target` (a fleet URL without credentials) has acknowledged;
  // 0 when it has none.
  virtual Result<long long> ReplicatedThrough(const std::string& target) = 0;
  // Records that `target` has every row up to and including `seq`.
  virtual Status MarkReplicated(const std::string& target, long long seq) = 0;
  // The highest seq written (0 when the outbox is empty).
  virtual Result<long long> LastSeq() = 0;

  // The map edges this car has stored scenes on (what "its route" is when
  // the caller names none), most recent first, at most `limit`.
  virtual Result<std::vector<std::string>> KnownEdges(int limit) = 0;
  // Replaces what is stored for each summary's (edge, pos_bucket, weather,
  // light), and drops the stored summaries of `edges` that the fleet no
  // longer reports (they fell below k).
  virtual Status StoreFleetSummaries(const std::vector<std::string>& edges,
                                     const std::vector<FleetPlaceSummary>& summaries) = 0;
};

}  // namespace scadas
