// MemoryOutbox (issue 18): the replicator's side of the car's memory, on its
// own connection to the same file the agent writes through SceneMemory.
#include "scadas/memory/memory_outbox.hpp"

#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include "memory_v4_schema.hpp"
#include "scadas/memory/scene_memory.hpp"
#include "test_fixtures.hpp"

namespace scadas {
namespace {

using testing::RainScene;
using testing::TempDir;

constexpr const char* kFleet = "postgresql://fleet.example/scadas";

SceneObservation Seen(const std::string& edge, double pos) {
  SceneObservation o;
  o.telemetry.edge = edge;
  o.telemetry.pos_m = pos;
  o.facts = RainScene();
  return o;
}

std::unique_ptr<SceneMemory> OpenMemory(const std::string& path) {
  SceneMemoryOptions o;
  o.driver = "alice";
  Result<std::unique_ptr<SceneMemory>> m = SceneMemory::Open(o, path);
  EXPECT_TRUE(m.ok()) << m.status().ToString();
  return m.ok() ? std::move(*m) : nullptr;
}

std::unique_ptr<MemoryOutbox> OpenOutbox(const std::string& path) {
  Result<std::unique_ptr<MemoryOutbox>> o = MemoryOutbox::Open(path);
  EXPECT_TRUE(o.ok()) << o.status().ToString();
  return o.ok() ? std::move(*o) : nullptr;
}

FleetPlaceSummary Summary(const std::string& edge, long long bucket, double median) {
  FleetPlaceSummary f;
  f.edge = edge;
  f.pos_bucket = bucket;
  f.weather = Weather::kRain;
  f.light = Light::kDay;
  f.drivers = 6;
  f.median_mph = median;
  f.p25_mph = median - 5;
  f.p75_mph = median + 5;
  f.updated = "2026-12-15T10:00:00Z";
  return f;
}

TEST(MemoryOutbox, TheReplicatorReadsWhatTheAgentWritesAndResumesFromItsMark) {
  TempDir dir;
  const std::string db = dir.file("car.db");
  auto memory = OpenMemory(db);
  ASSERT_TRUE(memory);
  Result<long long> scene = memory->RecordScene(Seen("e1", 10));
  Result<long long> rec = memory->RecordRecommendation(*scene, std::nullopt, 30, "rain");
  ASSERT_TRUE(memory->RecordDecision(*rec, DriverDecision::kModified, 25).ok());
  CommandResult cmd{{"set_speed", nlohmann::json{{"speed", 25}}}, true, "", 25};
  ASSERT_TRUE(memory->RecordCommand(*rec, cmd).ok());

  // While the agent's connection is still open.
  auto outbox = OpenOutbox(db);
  ASSERT_TRUE(outbox);
  EXPECT_EQ(*outbox->LastSeq(), 4);
  EXPECT_EQ(*outbox->ReplicatedThrough(kFleet), 0);
  Result<std::vector<OutboxRow>> rows = outbox->Read(0, 3);
  ASSERT_TRUE(rows.ok());
  ASSERT_EQ(rows->size(), 3u);  // the limit
  EXPECT_EQ((*rows)[0].kind, OutboxKind::kScene);
  EXPECT_EQ((*rows)[1].kind, OutboxKind::kRecommendation);
  EXPECT_EQ((*rows)[2].kind, OutboxKind::kDecision);
  EXPECT_EQ(ToString((*rows)[2].kind), "decision");
  EXPECT_EQ((*rows)[2].local_id, 1);
  EXPECT_EQ((*rows)[2].driver, "alice");
  nlohmann::json decision = nlohmann::json::parse((*rows)[2].payload);
  EXPECT_EQ(decision["final_mph"], 25.0);
  EXPECT_EQ(decision["recommended_mph"], 30.0);
  ASSERT_TRUE(outbox->MarkReplicated(kFleet, (*rows)[2].seq).ok());
  EXPECT_EQ(memory->Stats()->outbox_pending, 1);
  ASSERT_TRUE(outbox->MarkReplicated(kFleet, 1).ok());  // a late ack of an older batch
  EXPECT_EQ(*outbox->ReplicatedThrough(kFleet), 3);

  // Another write, then both processes "restart".
  ASSERT_TRUE(memory->RecordScene(Seen("e2", 10)).ok());
  memory.reset();
  outbox.reset();
  outbox = OpenOutbox(db);
  ASSERT_TRUE(outbox);
  Result<long long> mark = outbox->ReplicatedThrough(kFleet);
  ASSERT_EQ(*mark, 3);
  rows = outbox->Read(*mark, 100);
  ASSERT_EQ(rows->size(), 2u);
  EXPECT_EQ((*rows)[0].seq, 4);
  EXPECT_EQ((*rows)[0].kind, OutboxKind::kCommand);
  EXPECT_EQ(nlohmann::json::parse((*rows)[0].payload)["ok"], true);
  EXPECT_EQ((*rows)[1].kind, OutboxKind::kScene);
  EXPECT_EQ((*rows)[1].local_id, 2);
  EXPECT_EQ(*outbox->KnownEdges(10), (std::vector<std::string>{"e2", "e1"}));
  EXPECT_EQ(*outbox->KnownEdges(1), (std::vector<std::string>{"e2"}));
}

TEST(MemoryOutbox, StoredFleetSummariesAreWhatTheTurnReadsUntilTheFleetDropsThem) {
  TempDir dir;
  const std::string db = dir.file("car.db");
  auto memory = OpenMemory(db);
  ASSERT_TRUE(memory);
  auto outbox = OpenOutbox(db);
  ASSERT_TRUE(outbox);
  Telemetry at;
  at.edge = "e1";
  at.pos_m = 120;  // bucket 2
  EXPECT_FALSE(memory->FleetSummaryAt(at, RainScene())->has_value());

  ASSERT_TRUE(
      outbox->StoreFleetSummaries({"e1", "e2"}, {Summary("e1", 2, 30), Summary("e2", 0, 45)}).ok());
  auto here = memory->FleetSummaryAt(at, RainScene());
  ASSERT_TRUE(here.ok());
  ASSERT_TRUE(here->has_value());
  EXPECT_EQ((*here)->median_mph, 30);
  EXPECT_EQ((*here)->p25_mph, 25);
  EXPECT_EQ((*here)->drivers, 6);
  EXPECT_EQ((*here)->updated, "2026-12-15T10:00:00Z");
  SceneFacts fog = RainScene();
  fog.weather = Weather::kFog;
  EXPECT_FALSE(memory->FleetSummaryAt(at, fog)->has_value());  // other conditions
  at.pos_m = 160;                                              // bucket 3
  EXPECT_FALSE(memory->FleetSummaryAt(at, RainScene())->has_value());
  at.pos_m = 120;

  // The fleet no longer reports e1 (it fell below k); e2 is not asked about.
  ASSERT_TRUE(outbox->StoreFleetSummaries({"e1"}, {}).ok());
  EXPECT_FALSE(memory->FleetSummaryAt(at, RainScene())->has_value());
  Telemetry e2;
  e2.edge = "e2";
  EXPECT_TRUE(memory->FleetSummaryAt(e2, RainScene())->has_value());
  // A newer figure replaces the stored one.
  ASSERT_TRUE(outbox->StoreFleetSummaries({"e2"}, {Summary("e2", 0, 50)}).ok());
  EXPECT_EQ((*memory->FleetSummaryAt(e2, RainScene()))->median_mph, 50);
}

// Schema version 6 keeps the car's edges in a table; a version-5 file (the
// same file without it, scenes written since it was one included) is
// migrated on open and KnownEdges keeps its order: most recent first.
TEST(MemoryOutbox, KnownEdgesOfAVersion5DatabaseAreMigratedMostRecentFirst) {
  TempDir dir;
  const std::string db = dir.file("v5.db");
  {
    auto memory = OpenMemory(db);
    ASSERT_TRUE(memory);
    for (const char* edge : {"e1", "e2", "e3", "e1"}) {
      ASSERT_TRUE(memory->RecordScene(Seen(edge, 10)).ok());
    }
  }
  testing::ExecSql(db,
                   "DROP TRIGGER scenes_edge_seen; DROP TABLE scene_edges; "
                   "INSERT INTO scenes(time, edge, road_type, weather, traffic, light, embedding, "
                   "  embedding_version) SELECT time, 'e2', road_type, weather, traffic, light, "
                   "  embedding, embedding_version FROM scenes WHERE id = 1; "
                   "PRAGMA user_version=5;");
  // The outbox alone does not migrate: SceneMemory does, first.
  EXPECT_EQ(MemoryOutbox::Open(db).status().code(), Status::Code::kFailedPrecondition);
  auto memory = OpenMemory(db);
  ASSERT_TRUE(memory);
  EXPECT_EQ(memory->Stats()->schema_version, kSceneMemorySchemaVersion);
  auto outbox = OpenOutbox(db);
  ASSERT_TRUE(outbox);
  EXPECT_EQ(*outbox->KnownEdges(10), (std::vector<std::string>{"e2", "e1", "e3"}));
  // New scenes keep it current; a scene without an edge is no edge.
  ASSERT_TRUE(memory->RecordScene(Seen("e3", 10)).ok());
  ASSERT_TRUE(memory->RecordScene(Seen("", 0)).ok());
  ASSERT_TRUE(memory->RecordScene(Seen("e4", 10)).ok());
  EXPECT_EQ(*outbox->KnownEdges(10), (std::vector<std::string>{"e4", "e3", "e2", "e1"}));
  EXPECT_EQ(*outbox->KnownEdges(2), (std::vector<std::string>{"e4", "e3"}));
}

TEST(MemoryOutbox, ADatabaseWithoutAnOutboxIsRefused) {
  TempDir dir;
  const std::string empty = dir.file("empty.db");
  testing::WriteAll(empty, "");  // an empty file is an empty SQLite database
  Result<std::unique_ptr<MemoryOutbox>> o = MemoryOutbox::Open(empty);
  ASSERT_FALSE(o.ok());
  EXPECT_EQ(o.status().code(), Status::Code::kFailedPrecondition) << o.status().ToString();
  EXPECT_FALSE(MemoryOutbox::Open(dir.file("missing.db")).ok());
}

}  // namespace
}  // namespace scadas
