// Drivers are first-class in the scene memory (issue 18): a database from
// before drivers opens with its rows belonging to the default driver and
// backfilled into the outbox, and one car's drivers never see each other's
// scenes, recommendations or decisions.
#include <gtest/gtest.h>
#include <sqlite3.h>

#include <nlohmann/json.hpp>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "memory_v4_schema.hpp"
#include "scadas/memory/memory_outbox.hpp"
#include "scadas/memory/scene_memory.hpp"
#include "test_fixtures.hpp"

namespace scadas {
namespace {

using nlohmann::json;
using testing::RainScene;
using testing::TempDir;

SceneFacts FogScene() {
  SceneFacts f = RainScene();
  f.weather = Weather::kFog;
  f.visibility_m = 80;
  return f;
}

SceneObservation Seen(const std::string& edge, double pos, const SceneFacts& f) {
  SceneObservation o;
  o.telemetry.edge = edge;
  o.telemetry.pos_m = pos;
  o.facts = f;
  return o;
}

std::unique_ptr<SceneMemory> OpenAs(const std::string& path, const std::string& driver,
                                    const std::string& vehicle = "") {
  SceneMemoryOptions o;
  o.driver = driver;
  o.vehicle = vehicle;
  Result<std::unique_ptr<SceneMemory>> m = SceneMemory::Open(o, path);
  EXPECT_TRUE(m.ok()) << m.status().ToString();
  return m.ok() ? std::move(*m) : nullptr;
}

// A scene, a set_speed recommendation of `mph` on it and the driver's
// acceptance; the recommendation's id.
long long Confirm(SceneMemory& m, const SceneObservation& o, double mph) {
  Result<long long> scene = m.RecordScene(o);
  EXPECT_TRUE(scene.ok()) << scene.status().ToString();
  FunctionCall call{"set_speed", json{{"speed", mph}}};
  Result<long long> rec = m.RecordRecommendation(*scene, call, std::nullopt, "fog");
  EXPECT_TRUE(rec.ok()) << rec.status().ToString();
  EXPECT_TRUE(m.RecordDecision(*rec, DriverDecision::kAccepted, mph).ok());
  return *rec;
}

// Rows of a version-4 database (before drivers): two scenes, a
// recommendation, a modified decision, a command on it and one without.
constexpr const char* kV4Rows = R"sql(
INSERT INTO scenes(id, time, route, edge, lane, pos_m, pos_bucket, road_type, weather, visibility_m,
  traffic, light, embedding, embedding_version) VALUES
  (1, '2026-01-01T00:00:00.000Z', 'r1', 'e1', 0, 120, 2, 'urban', 'fog', 80, 'moderate', 'day', x'00', 0),
  (2, '2026-01-01T00:01:00.000Z', 'r1', 'e2', 1, 10, 0, 'urban', 'rain', NULL, 'light', 'night', x'00', 0);
INSERT INTO recommendations(id, scene_id, time, function, arguments, speed_mph, reason) VALUES
  (1, 1, '2026-01-01T00:00:01.000Z', 'set_speed', '{"speed":30}', 30, 'fog ahead');
INSERT INTO confirmations(id, recommendation_id, time, decision, final_speed_mph) VALUES
  (1, 1, '2026-01-01T00:00:02.000Z', 'modified', 35);
INSERT INTO commands(id, recommendation_id, time, function, arguments, ok, error) VALUES
  (1, 1, '2026-01-01T00:00:03.000Z', 'set_speed', '{"speed":35}', 1, ''),
  (2, NULL, '2026-01-01T00:05:00.000Z', 'set_gap', '{"gap":2}', 0, 'vehicle timed out');
PRAGMA user_version=4;
)sql";

TEST(MemoryDrivers, AVersion4DatabaseBelongsToTheDefaultDriverAndIsBackfilledIntoTheOutbox) {
  TempDir dir;
  const std::string db = dir.file("v4.db");
  testing::ExecSql(db, testing::kMemorySchemaV4);
  testing::ExecSql(db, kV4Rows);
  auto m = OpenAs(db, kDefaultDriver);
  ASSERT_TRUE(m);
  Result<MemoryStats> stats = m->Stats();
  ASSERT_TRUE(stats.ok());
  EXPECT_EQ(stats->schema_version, kSceneMemorySchemaVersion);
  EXPECT_EQ(stats->drivers, 1);
  const std::string vehicle = stats->vehicle_id;
  ASSERT_EQ(vehicle.size(), 16u);
  EXPECT_EQ(vehicle.find_first_not_of("0123456789abcdef"), std::string::npos) << vehicle;

  Result<std::vector<AuditEntry>> audit = m->Audit({});
  ASSERT_TRUE(audit.ok());
  ASSERT_EQ(audit->size(), 1u);
  EXPECT_EQ(audit->front().driver, kDefaultDriver);
  EXPECT_EQ(audit->front().final_mph, 35);
  Result<std::vector<MemoryHit>> hits = m->Recall(Seen("e1", 110, FogScene()), 5);
  ASSERT_TRUE(hits.ok());
  ASSERT_EQ(hits->size(), 2u);
  EXPECT_EQ(hits->front().scene_id, 1);
  EXPECT_TRUE(hits->front().same_place);
  EXPECT_EQ(hits->front().confirmed_speed_mph, 35);

  auto outbox = MemoryOutbox::Open(db);
  ASSERT_TRUE(outbox.ok()) << outbox.status().ToString();
  EXPECT_EQ(*(*outbox)->KnownEdges(10), (std::vector<std::string>{"e2", "e1"}));
  Result<std::vector<OutboxRow>> rows = (*outbox)->Read(0, 100);
  ASSERT_TRUE(rows.ok());
  ASSERT_EQ(rows->size(), 6u);
  const std::vector<std::pair<OutboxKind, long long>> want = {
      {OutboxKind::kScene, 1},    {OutboxKind::kScene, 2},   {OutboxKind::kRecommendation, 1},
      {OutboxKind::kDecision, 1}, {OutboxKind::kCommand, 1}, {OutboxKind::kCommand, 2}};
  for (size_t i = 0; i < rows->size(); ++i) {
    const OutboxRow& r = (*rows)[i];
    EXPECT_EQ(r.seq, static_cast<long long>(i + 1));
    EXPECT_EQ(r.kind, want[i].first) << i;
    EXPECT_EQ(r.local_id, want[i].second) << i;
    EXPECT_EQ(r.driver, kDefaultDriver);
    EXPECT_EQ(r.vehicle, vehicle);
    json p = json::parse(r.payload);
    EXPECT_EQ(p["driver"], kDefaultDriver) << r.payload;
    EXPECT_EQ(p["vehicle"], vehicle) << r.payload;
  }
  json scene = json::parse((*rows)[0].payload);
  EXPECT_EQ(scene["edge"], "e1");
  EXPECT_EQ(scene["pos_bucket"], 2);
  EXPECT_EQ(scene["weather"], "fog");
  EXPECT_EQ(scene["visibility_m"], 80.0);
  EXPECT_EQ(scene["route"], "r1");
  EXPECT_EQ(scene["time"], "2026-01-01T00:00:00.000Z");
  EXPECT_FALSE(scene.contains("description"));  // stays in the car
  EXPECT_TRUE(json::parse((*rows)[1].payload)["visibility_m"].is_null());
  json rec = json::parse((*rows)[2].payload);
  EXPECT_EQ(rec["scene_id"], 1);
  EXPECT_EQ(rec["arguments"], json({{"speed", 30}})) << rec.dump();
  EXPECT_EQ(rec["speed_mph"], 30.0);
  EXPECT_EQ(rec["reason"], "fog ahead");
  json dec = json::parse((*rows)[3].payload);
  EXPECT_EQ(dec["decision"], "modified");
  EXPECT_EQ(dec["final_mph"], 35.0);
  EXPECT_EQ(dec["recommended_mph"], 30.0);
  EXPECT_EQ(dec["edge"], "e1");
  EXPECT_EQ(dec["light"], "day");
  json cmd = json::parse((*rows)[4].payload);
  EXPECT_EQ(cmd["ok"], true);
  EXPECT_EQ(cmd["arguments"], json({{"speed", 35}}));
  json orphan = json::parse((*rows)[5].payload);
  EXPECT_TRUE(orphan["recommendation_id"].is_null());
  EXPECT_EQ(orphan["ok"], false);
  EXPECT_EQ(orphan["error"], "vehicle timed out");

  // Another driver at the wheel of the same car finds none of it.
  m.reset();
  auto bob = OpenAs(db, "bob");
  ASSERT_TRUE(bob);
  EXPECT_TRUE(bob->Recall(Seen("e1", 110, FogScene()), 5)->empty());
  EXPECT_TRUE(bob->Audit({})->empty());
}

TEST(MemoryDrivers, EachDriverRecallsAndAuditsOnlyTheirOwnChoices) {
  TempDir dir;
  const std::string db = dir.file("car.db");
  {
    auto alice = OpenAs(db, "alice");
    ASSERT_TRUE(alice);
    Confirm(*alice, Seen("fogbank", 200, FogScene()), 30);
  }
  {
    auto bob = OpenAs(db, "bob");
    ASSERT_TRUE(bob);
    Confirm(*bob, Seen("fogbank", 205, FogScene()), 40);
  }
  for (auto [driver, mph] : {std::pair{"alice", 30.0}, std::pair{"bob", 40.0}}) {
    auto m = OpenAs(db, driver);
    ASSERT_TRUE(m);
    Result<std::vector<MemoryHit>> hits = m->Recall(Seen("fogbank", 202, FogScene()), 10);
    ASSERT_TRUE(hits.ok());
    ASSERT_EQ(hits->size(), 1u) << driver;
    EXPECT_EQ(hits->front().confirmed_speed_mph, mph) << driver;
    Result<std::vector<AuditEntry>> audit = m->Audit({});
    ASSERT_EQ(audit->size(), 1u) << driver;
    EXPECT_EQ(audit->front().driver, driver);
    EXPECT_EQ(audit->front().final_mph, mph);
    EXPECT_EQ(m->Stats()->drivers, 2);
  }
}

// A frame of one colour with a darker band: two calls give the same bytes,
// so the view signatures match exactly.
std::string Frame() {
  cv::Mat img(120, 160, CV_8UC3, cv::Scalar(180, 180, 180));
  cv::rectangle(img, {0, 60}, {160, 120}, {60, 60, 60}, cv::FILLED);
  std::vector<uchar> buf;
  cv::imencode(".png", img, buf);
  return std::string(buf.begin(), buf.end());
}

TEST(MemoryDrivers, AnotherDriversViewOfThisPlaceIsNotRemembered) {
  TempDir dir;
  const std::string db = dir.file("car.db");
  SceneObservation o = Seen("fogbank", 200, FogScene());
  o.frame = Frame();
  {
    auto alice = OpenAs(db, "alice");
    ASSERT_TRUE(alice);
    ASSERT_TRUE(alice->RecordScene(o).ok());
    auto seen = alice->RecallSameView(o.telemetry, *o.frame);
    ASSERT_TRUE(seen.ok());
    EXPECT_TRUE(seen->has_value());  // the frame does match a stored view
  }
  auto bob = OpenAs(db, "bob");
  ASSERT_TRUE(bob);
  auto seen = bob->RecallSameView(o.telemetry, *o.frame);
  ASSERT_TRUE(seen.ok());
  EXPECT_FALSE(seen->has_value());
}

// The index holds every driver's scenes: when the nearest hundred are
// another driver's, Recall asks it for more until it has k of this driver's.
TEST(MemoryDrivers, RecallStillFindsKOfThisDriversScenesBehindAnotherDriversNearer) {
  TempDir dir;
  const std::string db = dir.file("car.db");
  {
    auto alice = OpenAs(db, "alice");
    ASSERT_TRUE(alice);
    SceneFacts clear = RainScene();
    clear.weather = Weather::kClear;
    clear.light = Light::kNight;
    for (int i = 0; i < 3; ++i)
      ASSERT_TRUE(alice->RecordScene(Seen("a" + std::to_string(i), 0, clear)).ok());
  }
  {
    auto bob = OpenAs(db, "bob");
    ASSERT_TRUE(bob);
    for (int i = 0; i < 150; ++i)
      ASSERT_TRUE(bob->RecordScene(Seen("b" + std::to_string(i), 0, FogScene())).ok());
  }
  auto alice = OpenAs(db, "alice");
  ASSERT_TRUE(alice);
  Result<std::vector<MemoryHit>> hits = alice->Recall(Seen("elsewhere", 0, FogScene()), 3);
  ASSERT_TRUE(hits.ok());
  ASSERT_EQ(hits->size(), 3u);
  for (const MemoryHit& h : *hits) EXPECT_EQ(h.edge[0], 'a') << h.edge;
}

// A write whose outbox row cannot be written stores nothing: the fleet
// could otherwise never learn of it.
TEST(MemoryDrivers, AWriteWhoseOutboxRowFailsLeavesNeither) {
  TempDir dir;
  const std::string db = dir.file("car.db");
  auto m = OpenAs(db, "alice");
  ASSERT_TRUE(m);
  Confirm(*m, Seen("e1", 0, FogScene()), 30);
  testing::ExecSql(db,
                   "CREATE TRIGGER outbox_refuses BEFORE INSERT ON outbox "
                   "BEGIN SELECT RAISE(ABORT, 'outbox refused'); END;");
  EXPECT_FALSE(m->RecordScene(Seen("e2", 0, FogScene())).ok());
  EXPECT_FALSE(m->RecordRecommendation(1, std::nullopt, 25, "").ok());
  EXPECT_FALSE(m->RecordDecision(1, DriverDecision::kRejected, std::nullopt).ok());
  EXPECT_FALSE(
      m->RecordCommand(1, CommandResult{{"set_speed", json{{"speed", 25}}}, true, "", {}}).ok());
  Result<MemoryStats> s = m->Stats();
  EXPECT_EQ(s->scenes, 1);
  EXPECT_EQ(s->recommendations, 1);
  EXPECT_EQ(s->confirmations, 1);
  EXPECT_EQ(s->commands, 0);
  EXPECT_EQ(s->index_rows, 1);  // the refused scene is not findable either
  testing::ExecSql(db, "DROP TRIGGER outbox_refuses;");
  EXPECT_TRUE(m->RecordScene(Seen("e2", 0, FogScene())).ok());  // and the memory still works
}

TEST(MemoryDrivers, AGivenVehicleIsStoredOnCreationAndStampsItsRows) {
  TempDir dir;
  const std::string db = dir.file("car.db");
  {
    auto m = OpenAs(db, "alice", "shuttle-7");
    ASSERT_TRUE(m);
    Confirm(*m, Seen("e1", 0, FogScene()), 30);
    EXPECT_EQ(m->Stats()->vehicle_id, "shuttle-7");
  }
  {
    auto m = OpenAs(db, "alice", "loaner-2");  // a given vehicle overrides, per row
    ASSERT_TRUE(m);
    ASSERT_TRUE(m->RecordScene(Seen("e2", 0, FogScene())).ok());
    EXPECT_EQ(m->Stats()->vehicle_id, "shuttle-7");
  }
  auto outbox = MemoryOutbox::Open(db);
  ASSERT_TRUE(outbox.ok());
  auto rows = (*outbox)->Read(0, 10);
  ASSERT_EQ(rows->size(), 4u);
  EXPECT_EQ((*rows)[0].vehicle, "shuttle-7");
  EXPECT_EQ((*rows)[2].vehicle, "shuttle-7");
  EXPECT_EQ((*rows)[3].vehicle, "loaner-2");
  EXPECT_EQ(json::parse((*rows)[3].payload)["vehicle"], "loaner-2");
}

}  // namespace
}  // namespace scadas
