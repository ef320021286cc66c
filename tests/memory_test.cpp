// Scene memory: real SQLite files in temp dirs, real faiss, real OpenCV.
#include <gtest/gtest.h>
#include <signal.h>
#include <sqlite3.h>
#include <sys/wait.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <map>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <random>
#include <set>
#include <sstream>

#include "memory_v4_schema.hpp"
#include "scadas/memory/scene_memory.hpp"
#include "test_fixtures.hpp"

namespace scadas {
namespace {

using testing::RainScene;

namespace fs = std::filesystem;
using testing::ReadAll;
using testing::TempDir;
using testing::WriteAll;

SceneObservation At(const std::string& edge, double pos, SceneFacts f) {
  SceneObservation o;
  o.telemetry.edge = edge;
  o.telemetry.pos_m = pos;
  o.telemetry.speed_limit_mph = 45;
  o.facts = f;
  o.description = Describe(f);
  return o;
}

// A front-camera-like frame: sky, road, lane markings, a car; `shift` moves
// the whole picture sideways, `noise` adds Gaussian sensor noise.
std::string RoadFrame(int shift, double noise, unsigned seed, cv::Scalar sky = {200, 170, 140}) {
  cv::Mat img(240, 320, CV_8UC3, sky);
  cv::rectangle(img, {0, 120}, {320, 240}, {90, 110, 90}, cv::FILLED);
  std::vector<cv::Point> road = {
      {140 + shift, 120}, {180 + shift, 120}, {300 + shift, 240}, {20 + shift, 240}};
  cv::fillConvexPoly(img, road, cv::Scalar(70, 70, 70));
  cv::line(img, {160 + shift, 125}, {160 + shift, 240}, {230, 230, 230}, 3);
  cv::rectangle(img, {150 + shift, 150}, {185 + shift, 175}, {40, 40, 160}, cv::FILLED);
  if (noise > 0) {
    cv::Mat n(img.size(), CV_16SC3);
    cv::theRNG().state = seed;
    cv::randn(n, cv::Scalar::all(0), cv::Scalar::all(noise));
    cv::Mat tmp;
    img.convertTo(tmp, CV_16SC3);
    tmp += n;
    tmp.convertTo(img, CV_8UC3);
  }
  std::vector<uchar> buf;
  cv::imencode(".jpg", img, buf);
  return std::string(buf.begin(), buf.end());
}

std::unique_ptr<SceneMemory> MustOpen(const std::string& path, SceneMemoryOptions o = {}) {
  Result<std::unique_ptr<SceneMemory>> m = SceneMemory::Open(o, path);
  EXPECT_TRUE(m.ok()) << m.status().ToString();
  return m.ok() ? std::move(*m) : nullptr;
}

// One recommendation + decision at (edge, pos); returns the recommendation id.
long long Decide(SceneMemory& m, const SceneObservation& o, double recommended, DriverDecision d,
                 std::optional<double> final_mph) {
  Result<long long> scene = m.RecordScene(o);
  EXPECT_TRUE(scene.ok()) << scene.status().ToString();
  Result<long long> rec = m.RecordRecommendation(
      *scene, FunctionCall{"set_speed", {{"speed", recommended}}}, std::nullopt, "test");
  EXPECT_TRUE(rec.ok()) << rec.status().ToString();
  EXPECT_TRUE(m.RecordDecision(*rec, d, final_mph).ok());
  return *rec;
}

TEST(SceneEmbedding, NoisyShiftedFramesOfOnePlaceScoreAboveTheRevisitThreshold) {
  std::vector<float> base = EmbedScene(RainScene(), RoadFrame(0, 0, 1));
  ASSERT_EQ(static_cast<int>(base.size()), EmbeddingDim());
  double norm = 0;
  for (float x : base) norm += double(x) * x;
  EXPECT_NEAR(norm, 1.0, 1e-5);
  double worst = 1;
  for (int i = 0; i < 10; ++i) {
    double s = Similarity(base, EmbedScene(RainScene(), RoadFrame((i % 5) - 2, 8, 100 + i)));
    worst = std::min(worst, s);
  }
  std::cout << "[ figures  ] worst similarity of 10 noisy, shifted revisits: " << worst << "\n";
  EXPECT_GT(worst, 0.95);
  EXPECT_GT(worst, kRevisitMinSimilarity);
}

TEST(SceneEmbedding, AChangeOfWeatherScoresBelowTheRevisitThreshold) {
  SceneFacts clear = RainScene();
  clear.weather = Weather::kClear;
  clear.visibility_m = 1000;
  double same_frame = Similarity(EmbedScene(RainScene(), RoadFrame(0, 0, 1)),
                                 EmbedScene(clear, RoadFrame(0, 0, 1)));
  double no_frame =
      Similarity(EmbedScene(RainScene(), std::nullopt), EmbedScene(clear, std::nullopt));
  std::cout << "[ figures  ] rain vs clear: " << same_frame << " (same frame), " << no_frame
            << " (no frame)\n";
  EXPECT_LT(same_frame, 0.75);
  EXPECT_LT(no_frame, 0.75);
  // Traffic and a little visibility wander are not a change of scene.
  SceneFacts busier = RainScene();
  busier.traffic = Traffic::kHeavy;
  busier.visibility_m = 300;
  EXPECT_GT(Similarity(EmbedScene(RainScene(), std::nullopt), EmbedScene(busier, std::nullopt)),
            kRevisitMinSimilarity);
  // A frame on one side only: the facts decide.
  EXPECT_NEAR(Similarity(EmbedScene(RainScene(), RoadFrame(0, 0, 1)),
                         EmbedScene(RainScene(), std::nullopt)),
              1.0, 1e-6);
  // An undecodable frame is no frame.
  EXPECT_EQ(EmbedScene(RainScene(), std::string("not a jpeg")),
            EmbedScene(RainScene(), std::nullopt));
}

TEST(SceneMemoryStore, RecallFindsTheSamePlaceWithTheDriversDecisionAcrossReopen) {
  TempDir dir;
  std::string db = dir.file("sub/dir/memory.db");  // parent folders are created
  {
    auto m = MustOpen(db);
    ASSERT_TRUE(m);
    Decide(*m, At("e12", 130, RainScene()), 30, DriverDecision::kModified, 35);
    SceneFacts clear = RainScene();
    clear.weather = Weather::kClear;
    Decide(*m, At("e40", 60, clear), 45, DriverDecision::kAccepted, 45);
  }
  auto m = MustOpen(db);
  ASSERT_TRUE(m);
  Result<std::vector<MemoryHit>> hits = m->Recall(At("e12", 140, RainScene()), 5);
  ASSERT_TRUE(hits.ok()) << hits.status().ToString();
  ASSERT_EQ(hits->size(), 2u);
  const MemoryHit& h = hits->front();
  EXPECT_TRUE(h.same_place);
  EXPECT_TRUE(h.same_conditions);
  EXPECT_EQ(h.decision, "modified");
  EXPECT_EQ(h.confirmed_speed_mph, 35);
  EXPECT_EQ(h.recommended_speed_mph, 30);
  EXPECT_GT(h.similarity, 0.99);
  EXPECT_FALSE((*hits)[1].same_place);
  // 30 m further on is another place.
  hits = m->Recall(At("e12", 170, RainScene()), 5);
  ASSERT_TRUE(hits.ok());
  EXPECT_FALSE(hits->front().same_place);
}

TEST(SceneMemoryStore, RejectionIsStoredWithoutAFinalValue) {
  TempDir dir;
  auto m = MustOpen(dir.file("m.db"));
  ASSERT_TRUE(m);
  Decide(*m, At("e1", 10, RainScene()), 30, DriverDecision::kRejected, 30);
  auto hits = m->Recall(At("e1", 10, RainScene()), 3);
  ASSERT_TRUE(hits.ok());
  ASSERT_EQ(hits->size(), 1u);
  EXPECT_EQ(hits->front().decision, "rejected");
  EXPECT_FALSE(hits->front().confirmed_speed_mph);
  EXPECT_EQ(hits->front().recommended_speed_mph, 30);
}

struct IndexCase {
  const char* name;
  void (*damage)(const std::string& index_path);
  const char* reason;
};

class IndexRebuild : public ::testing::TestWithParam<IndexCase> {};

TEST_P(IndexRebuild, DamagedIndexIsRebuiltFromSqliteNotAnError) {
  TempDir dir;
  std::string db = dir.file("m.db");
  {
    auto m = MustOpen(db);
    ASSERT_TRUE(m);
    for (int i = 0; i < 20; ++i)
      Decide(*m, At("e" + std::to_string(i), 10, RainScene()), 30, DriverDecision::kAccepted, 30);
  }
  ASSERT_TRUE(fs::exists(IndexPathFor(db)));
  GetParam().damage(IndexPathFor(db));
  auto m = MustOpen(db);
  ASSERT_TRUE(m);
  Result<MemoryStats> s = m->Stats();
  ASSERT_TRUE(s.ok());
  EXPECT_EQ(s->last_rebuild_reason, GetParam().reason);
  EXPECT_EQ(s->index_rows, 20);
  EXPECT_EQ(s->scenes, 20);
  std::cout << "[ figures  ] rebuild (" << GetParam().name << ", 20 rows): " << s->last_rebuild_ms
            << " ms\n";
  auto hits = m->Recall(At("e7", 10, RainScene()), 3);
  ASSERT_TRUE(hits.ok());
  ASSERT_FALSE(hits->empty());
  EXPECT_TRUE(hits->front().same_place);
  EXPECT_EQ(hits->front().confirmed_speed_mph, 30);
}

INSTANTIATE_TEST_SUITE_P(
    Damage, IndexRebuild,
    ::testing::Values(
        IndexCase{"deleted", [](const std::string& p) { fs::remove(p); }, "index missing"},
        IndexCase{"garbage", [](const std::string& p) { WriteAll(p, "this is not a faiss index"); },
                  "index unreadable"},
        IndexCase{"truncated",
                  [](const std::string& p) {
                    std::string b = ReadAll(p);
                    WriteAll(p, b.substr(0, b.size() / 2));
                  },
                  "index unreadable"},
        IndexCase{"one byte flipped",
                  [](const std::string& p) {
                    std::string b = ReadAll(p);
                    b[b.size() - 20] = static_cast<char>(b[b.size() - 20] ^ 0x5a);
                    WriteAll(p, b);
                  },
                  "index unreadable"},
        IndexCase{"old embedding version",
                  [](const std::string& p) {
                    std::string j = ReadAll(p + ".json");
                    j.replace(j.find("\"embedding_version\":1"), 21, "\"embedding_version\":0");
                    WriteAll(p + ".json", j);
                  },
                  "embedding version changed"},
        IndexCase{"claims rows SQLite lacks",
                  [](const std::string& p) {
                    std::string j = ReadAll(p + ".json");
                    j.replace(j.find("\"max_id\":20"), 11, "\"max_id\":99");
                    WriteAll(p + ".json", j);
                  },
                  "index stale"},
        // A dimension no int holds (converting it was undefined behaviour).
        IndexCase{"dimension out of range",
                  [](const std::string& p) {
                    std::string j = ReadAll(p + ".json");
                    size_t at = j.find("\"dim\":");
                    j.replace(at, j.find_first_of(",}", at) - at, "\"dim\":1e300");
                    WriteAll(p + ".json", j);
                  },
                  "index unreadable"}),
    [](const auto& param_info) {
      std::string n = param_info.param.name;
      for (char& c : n) c = std::isalnum(static_cast<unsigned char>(c)) ? c : '_';
      return n;
    });

TEST(SceneMemoryStore, AnIndexThatLagsBehindCatchesUpWithoutARebuild) {
  TempDir dir;
  std::string db = dir.file("m.db");
  {
    auto m = MustOpen(db);
    ASSERT_TRUE(m);
    Decide(*m, At("a", 0, RainScene()), 30, DriverDecision::kAccepted, 30);
  }
  std::string idx = ReadAll(IndexPathFor(db)), meta = ReadAll(IndexPathFor(db) + ".json");
  {
    auto m = MustOpen(db);
    ASSERT_TRUE(m);
    Decide(*m, At("b", 0, RainScene()), 25, DriverDecision::kAccepted, 25);
  }
  // As if the second writer had been killed before saving its index.
  WriteAll(IndexPathFor(db), idx);
  WriteAll(IndexPathFor(db) + ".json", meta);
  auto m = MustOpen(db);
  ASSERT_TRUE(m);
  auto s = m->Stats();
  ASSERT_TRUE(s.ok());
  EXPECT_EQ(s->index_rows, 2);
  EXPECT_EQ(s->last_rebuild_reason, "index missing");  // the first open's, not a new one
}

TEST(SceneMemoryStore, IndexTurnsHnswPastTheThresholdAndStillFindsThePlace) {
  TempDir dir;
  SceneMemoryOptions o;
  o.hnsw_threshold = 100;
  std::string db = dir.file("m.db");
  {
    auto m = MustOpen(db, o);
    ASSERT_TRUE(m);
    for (int i = 0; i < 150; ++i) {
      SceneFacts f = RainScene();
      f.weather = static_cast<Weather>(1 + i % 3);
      f.visibility_m = 50 + 10 * i;
      ASSERT_TRUE(m->RecordScene(At("e" + std::to_string(i), 5, f)).ok());
    }
    auto s = m->Stats();
    ASSERT_TRUE(s.ok());
    EXPECT_EQ(s->index_kind, "hnsw");
    EXPECT_EQ(s->index_rows, 150);
  }
  auto m = MustOpen(db, o);
  ASSERT_TRUE(m);
  auto s = m->Stats();
  EXPECT_EQ(s->index_kind, "hnsw");
  auto hits = m->Recall(At("e77", 5, RainScene()), 5);
  ASSERT_TRUE(hits.ok());
  ASSERT_FALSE(hits->empty());
  EXPECT_EQ(hits->front().scene_id, 78);
  EXPECT_EQ(hits->size(), 5u);
}

TEST(SceneMemoryStore, AuditFiltersByWeatherRoadAndTimeAndStatsCountRows) {
  TempDir dir;
  std::string db = dir.file("m.db");
  SceneMemoryOptions early, late;
  early.fixed_time = "2026-01-01T08:00:00.000Z";
  late.fixed_time = "2026-06-01T08:00:00.000Z";
  SceneFacts fog = RainScene();
  fog.weather = Weather::kFog;
  fog.visibility_m = 60;
  SceneFacts highway_fog = fog;
  highway_fog.road_type = RoadType::kHighway;
  {
    auto m = MustOpen(db, early);
    ASSERT_TRUE(m);
    Decide(*m, At("a", 0, RainScene()), 30, DriverDecision::kAccepted, 30);
    Decide(*m, At("b", 0, fog), 25, DriverDecision::kModified, 20);
  }
  {
    auto m = MustOpen(db, late);
    ASSERT_TRUE(m);
    Decide(*m, At("c", 0, highway_fog), 30, DriverDecision::kRejected, std::nullopt);
    CommandResult c{FunctionCall{"set_speed", {{"speed", 30}}}, true, "", std::nullopt};
    ASSERT_TRUE(m->RecordCommand(std::nullopt, c).ok());
  }
  auto m = MustOpen(db);
  ASSERT_TRUE(m);
  AuditFilter f;
  auto all = m->Audit(f);
  ASSERT_TRUE(all.ok());
  ASSERT_EQ(all->size(), 3u);
  EXPECT_EQ(all->front().edge, "c");  // newest first
  f.weather = Weather::kFog;
  auto in_fog = m->Audit(f);
  ASSERT_EQ(in_fog->size(), 2u);
  f.road = RoadType::kUrban;
  auto urban_fog = m->Audit(f);
  ASSERT_EQ(urban_fog->size(), 1u);
  EXPECT_EQ(urban_fog->front().decision, "modified");
  EXPECT_EQ(urban_fog->front().final_mph, 20);
  EXPECT_EQ(urban_fog->front().recommended_mph, 25);
  AuditFilter since;
  since.since = "2026-03";
  auto recent = m->Audit(since);
  ASSERT_EQ(recent->size(), 1u);
  EXPECT_EQ(recent->front().decision, "rejected");
  EXPECT_FALSE(recent->front().final_mph);

  auto s = m->Stats();
  ASSERT_TRUE(s.ok());
  EXPECT_EQ(s->scenes, 3);
  EXPECT_EQ(s->recommendations, 3);
  EXPECT_EQ(s->confirmations, 3);
  EXPECT_EQ(s->commands, 1);
  EXPECT_EQ(s->index_kind, "flat");
  EXPECT_EQ(s->schema_version, kSceneMemorySchemaVersion);
  EXPECT_GT(s->db_bytes, 0);
  EXPECT_GT(s->index_bytes, 0);
  EXPECT_FALSE(s->last_rebuild.empty());
}

TEST(SceneMemoryErrors, ACorruptDatabaseIsReportedClearlyAndLeftUntouched) {
  TempDir dir;
  std::string db = dir.file("m.db");
  std::string junk(8192, '\0');
  for (size_t i = 0; i < junk.size(); ++i) junk[i] = static_cast<char>((i * 7919) % 251);
  WriteAll(db, junk);
  Result<std::unique_ptr<SceneMemory>> m = SceneMemory::Open({}, db);
  ASSERT_FALSE(m.ok());
  EXPECT_EQ(m.status().code(), Status::Code::kInvalidArgument);
  EXPECT_NE(m.status().message().find("is not a scadas memory database or is corrupt"),
            std::string::npos)
      << m.status().message();
  EXPECT_NE(m.status().message().find(db), std::string::npos);
  EXPECT_EQ(ReadAll(db), junk);
  EXPECT_FALSE(fs::exists(db + "-wal"));
  EXPECT_FALSE(fs::exists(IndexPathFor(db)));
}

TEST(SceneMemoryErrors, AForeignSqliteDatabaseIsNotTakenOver) {
  TempDir dir;
  std::string db = dir.file("other.db");
  sqlite3* h = nullptr;
  ASSERT_EQ(sqlite3_open(db.c_str(), &h), SQLITE_OK);
  ASSERT_EQ(sqlite3_exec(h, "CREATE TABLE songs(title TEXT)", nullptr, nullptr, nullptr),
            SQLITE_OK);
  sqlite3_close(h);
  std::string before = ReadAll(db);
  Result<std::unique_ptr<SceneMemory>> m = SceneMemory::Open({}, db);
  ASSERT_FALSE(m.ok());
  EXPECT_NE(m.status().message().find("not a scadas memory database"), std::string::npos);
  EXPECT_EQ(ReadAll(db), before);
}

TEST(SceneMemoryErrors, ReadOnlyOpenRecallsButRefusesWrites) {
  TempDir dir;
  std::string db = dir.file("m.db");
  {
    auto m = MustOpen(db);
    ASSERT_TRUE(m);
    Decide(*m, At("e", 0, RainScene()), 30, DriverDecision::kAccepted, 30);
  }
  SceneMemoryOptions ro;
  ro.read_only = true;
  auto m = MustOpen(db, ro);
  ASSERT_TRUE(m);
  auto hits = m->Recall(At("e", 0, RainScene()), 3);
  ASSERT_TRUE(hits.ok());
  EXPECT_EQ(hits->size(), 1u);
  Result<long long> w = m->RecordScene(At("e", 0, RainScene()));
  ASSERT_FALSE(w.ok());
  EXPECT_EQ(w.status().code(), Status::Code::kFailedPrecondition);
  EXPECT_NE(w.status().message().find("read-only"), std::string::npos);
  EXPECT_FALSE(SceneMemory::Open(ro, dir.file("missing.db")).ok());
}

TEST(SceneMemoryErrors, AFullDiskFailsTheWriteWithAClearMessageAndLosesNothing) {
  TempDir dir;
  std::string db = dir.file("m.db");
  SceneMemoryOptions full;
  full.max_page_count = 20;  // an 80 KiB "disk" (schema v5 takes 15 pages of it)
  long long stored = 0;
  Status failure;
  {
    auto m = MustOpen(db, full);
    ASSERT_TRUE(m);
    for (int i = 0; i < 1000 && failure.ok(); ++i) {
      Result<long long> id = m->RecordScene(At("e" + std::to_string(i), 0, RainScene()));
      if (id.ok()) {
        stored = *id;
      } else {
        failure = id.status();
      }
    }
  }
  ASSERT_FALSE(failure.ok());
  EXPECT_EQ(failure.code(), Status::Code::kIOError);
  EXPECT_NE(failure.message().find("disk is full"), std::string::npos) << failure.message();
  EXPECT_GT(stored, 10);
  auto m = MustOpen(db);
  ASSERT_TRUE(m);
  auto s = m->Stats();
  EXPECT_EQ(s->scenes, stored);
}

TEST(SceneMemoryStore, AVersion1DatabaseIsMigratedWithItsRowsKept) {
  TempDir dir;
  std::string db = dir.file("v1.db");
  sqlite3* h = nullptr;
  ASSERT_EQ(sqlite3_open(db.c_str(), &h), SQLITE_OK);
  // The version-1 schema, as the first release wrote it.
  const char* v1 = R"sql(
CREATE TABLE meta(key TEXT PRIMARY KEY, value TEXT NOT NULL);
CREATE TABLE scenes(id INTEGER PRIMARY KEY, time TEXT NOT NULL, session TEXT NOT NULL DEFAULT '',
  route TEXT NOT NULL DEFAULT '', edge TEXT NOT NULL DEFAULT '', lane INTEGER NOT NULL DEFAULT 0,
  pos_m REAL NOT NULL DEFAULT 0, road_type TEXT NOT NULL, weather TEXT NOT NULL, visibility_m REAL,
  traffic TEXT NOT NULL, light TEXT NOT NULL, description TEXT NOT NULL DEFAULT '',
  embedding BLOB NOT NULL, embedding_version INTEGER NOT NULL);
CREATE TABLE recommendations(id INTEGER PRIMARY KEY, scene_id INTEGER NOT NULL REFERENCES scenes(id),
  time TEXT NOT NULL, function TEXT, arguments TEXT, speed_mph REAL, reason TEXT NOT NULL DEFAULT '');
CREATE TABLE confirmations(id INTEGER PRIMARY KEY, recommendation_id INTEGER NOT NULL REFERENCES recommendations(id),
  time TEXT NOT NULL, decision TEXT NOT NULL CHECK (decision IN ('accepted', 'rejected', 'modified')),
  final_speed_mph REAL);
CREATE TABLE commands(id INTEGER PRIMARY KEY, recommendation_id INTEGER REFERENCES recommendations(id),
  time TEXT NOT NULL, function TEXT NOT NULL, arguments TEXT NOT NULL, ok INTEGER NOT NULL, error TEXT NOT NULL DEFAULT '');
CREATE INDEX recommendations_scene ON recommendations(scene_id);
CREATE INDEX confirmations_recommendation ON confirmations(recommendation_id);
INSERT INTO scenes(time, edge, pos_m, road_type, weather, visibility_m, traffic, light, embedding, embedding_version)
  VALUES('2025-01-01T00:00:00.000Z', 'old_edge', 120, 'urban', 'rain', 250, 'moderate', 'day', x'00', 0);
INSERT INTO recommendations(scene_id, time, function, arguments, speed_mph) VALUES(1, '2025-01-01T00:00:00.000Z', 'set_speed', '{"speed":30}', 30);
INSERT INTO confirmations(recommendation_id, time, decision, final_speed_mph) VALUES(1, '2025-01-01T00:00:01.000Z', 'modified', 35);
PRAGMA user_version=1;
)sql";
  ASSERT_EQ(sqlite3_exec(h, v1, nullptr, nullptr, nullptr), SQLITE_OK) << sqlite3_errmsg(h);
  sqlite3_close(h);
  auto m = MustOpen(db);
  ASSERT_TRUE(m);
  auto s = m->Stats();
  EXPECT_EQ(s->schema_version, kSceneMemorySchemaVersion);
  EXPECT_EQ(s->last_rebuild_reason, "embedding version changed");
  auto hits = m->Recall(At("old_edge", 110, RainScene()), 3);
  ASSERT_TRUE(hits.ok());
  ASSERT_EQ(hits->size(), 1u);
  EXPECT_TRUE(hits->front().same_place);  // pos_bucket filled in by the migration
  EXPECT_EQ(hits->front().confirmed_speed_mph, 35);
  EXPECT_GT(hits->front().similarity, 0.99);  // re-embedded from its facts
}

// A database of schema version 4 written outside the API, with the driver's
// decisions in every shape: Recall reports per scene the latest decision,
// the value the driver ended with, and what that decision was on (else the
// latest recommendation), as the code before the scene memory split did
// (it packed them into one "decision|final|recommended" string).
TEST(SceneMemoryStore, AVersion4DatabaseRecallsEachScenesLatestDecision) {
  TempDir dir;
  std::string db = dir.file("v4.db");
  sqlite3* h = nullptr;
  ASSERT_EQ(sqlite3_open(db.c_str(), &h), SQLITE_OK);
  ASSERT_EQ(sqlite3_exec(h, testing::kMemorySchemaV4, nullptr, nullptr, nullptr), SQLITE_OK)
      << sqlite3_errmsg(h);
  const char* v4 = R"sql(
WITH RECURSIVE n(i) AS (SELECT 1 UNION ALL SELECT i + 1 FROM n WHERE i < 7)
INSERT INTO scenes(id, time, edge, pos_m, pos_bucket, road_type, weather, visibility_m, traffic,
  light, embedding, embedding_version)
  SELECT i, '2026-01-01T00:00:00.000Z', 'e1', i * 100, i * 2, 'urban', 'rain', 250, 'moderate',
    'day', x'00', 0 FROM n;
INSERT INTO recommendations(id, scene_id, time, speed_mph) VALUES
  (1, 1, 't', 30),
  (2, 2, 't', 40), (3, 2, 't', 45),
  (4, 3, 't', NULL), (5, 3, 't', 50),
  (6, 4, 't', 25),
  (7, 5, 't', 33.5),
  (8, 7, 't', 60), (9, 7, 't', 55);
INSERT INTO confirmations(recommendation_id, time, decision, final_speed_mph) VALUES
  (1, 't', 'modified', 35),
  (2, 't', 'accepted', 40),
  (4, 't', 'rejected', NULL),
  (6, 't', 'accepted', 25), (6, 't', 'modified', 20),
  (9, 't', 'accepted', 55), (8, 't', 'modified', 58);
PRAGMA user_version=4;
)sql";
  ASSERT_EQ(sqlite3_exec(h, v4, nullptr, nullptr, nullptr), SQLITE_OK) << sqlite3_errmsg(h);
  sqlite3_close(h);
  auto m = MustOpen(db);
  ASSERT_TRUE(m);
  EXPECT_EQ(m->Stats()->schema_version, kSceneMemorySchemaVersion);
  auto hits = m->Recall(At("e1", 100, RainScene()), 10);
  ASSERT_TRUE(hits.ok()) << hits.status().ToString();
  ASSERT_EQ(hits->size(), 7u);
  EXPECT_EQ(hits->front().scene_id, 1);  // the one at this place
  struct Want {
    std::string decision;
    std::optional<double> confirmed, recommended;
  };
  const std::map<long long, Want> want = {
      {1, {"modified", 35, 30}},
      {2, {"accepted", 40, 40}},            // decided on 40; the later 45 undecided
      {3, {"rejected", std::nullopt, 50}},  // decided on no value: the latest recommendation
      {4, {"modified", 20, 25}},            // the later of two decisions
      {5, {"", std::nullopt, 33.5}},        // recommended, never decided
      {6, {"", std::nullopt, std::nullopt}},
      {7, {"modified", 58, 60}},  // the latest decision, on the earlier recommendation
  };
  for (const MemoryHit& hit : *hits) {
    const Want& w = want.at(hit.scene_id);
    EXPECT_EQ(hit.decision, w.decision) << "scene " << hit.scene_id;
    EXPECT_EQ(hit.confirmed_speed_mph, w.confirmed) << "scene " << hit.scene_id;
    EXPECT_EQ(hit.recommended_speed_mph, w.recommended) << "scene " << hit.scene_id;
  }
}

TEST(SceneMemoryDurability, SigkillDuringWritesLosesNoAcknowledgedDecision) {
  TempDir dir;
  std::string db = dir.file("m.db");
  int fds[2];
  ASSERT_EQ(pipe(fds), 0);
  pid_t child = fork();
  ASSERT_GE(child, 0);
  if (child == 0) {
    close(fds[0]);
    Result<std::unique_ptr<SceneMemory>> m = SceneMemory::Open({}, db);
    if (!m.ok()) _exit(3);
    for (int i = 0;; ++i) {
      Result<long long> scene = (*m)->RecordScene(At("e" + std::to_string(i), 0, RainScene()));
      if (!scene.ok()) _exit(4);
      Result<long long> rec = (*m)->RecordRecommendation(*scene, std::nullopt, 30, "");
      if (!rec.ok()) _exit(5);
      if (!(*m)->RecordDecision(*rec, DriverDecision::kModified, 30 + i % 7).ok()) _exit(6);
      long long acked = *rec;  // acknowledged: the decision call returned ok
      if (write(fds[1], &acked, sizeof acked) != sizeof acked) _exit(7);
    }
  }
  close(fds[1]);
  long long last = 0, got = 0;
  while (got < 60 && read(fds[0], &last, sizeof last) == sizeof last) ++got;
  kill(child, SIGKILL);
  int status = 0;
  waitpid(child, &status, 0);
  close(fds[0]);
  ASSERT_EQ(got, 60);
  ASSERT_TRUE(WIFSIGNALED(status));
  auto m = MustOpen(db);
  ASSERT_TRUE(m);
  AuditFilter f;
  f.decided_only = true;
  f.limit = 100000;
  auto rows = m->Audit(f);
  ASSERT_TRUE(rows.ok());
  std::set<long long> decided;
  for (const AuditEntry& e : *rows) decided.insert(e.recommendation_id);
  for (long long id = 1; id <= last; ++id) EXPECT_TRUE(decided.count(id)) << "lost decision " << id;
  auto s = m->Stats();
  EXPECT_GE(s->confirmations, last);
  EXPECT_EQ(s->index_rows, s->scenes);  // the stale index was brought up to date
}

TEST(SceneMemoryBench, SmallRunPrintsFigures) {
  TempDir dir;
  MemoryBenchOptions o;
  o.rows = 3000;
  o.queries = 200;
  o.dir = dir.file("bench");
  Result<MemoryBenchResult> r = RunMemoryBench(o);
  ASSERT_TRUE(r.ok()) << r.status().ToString();
  std::cout << "[ figures  ] bench rows=" << r->rows << " insert_per_s=" << r->insert_per_s
            << " p50_ms=" << r->p50_ms << " p99_ms=" << r->p99_ms << " frame_ms=" << r->frame_ms
            << " turn_p99_ms=" << r->turn_p99_ms << " recall_at_10=" << r->recall_at_10
            << " rss_mb=" << r->rss_mb << " index=" << r->index << "\n";
  EXPECT_EQ(r->rows, 3000);
  EXPECT_EQ(r->index, "flat");
  EXPECT_DOUBLE_EQ(r->recall_at_10, 1.0);  // flat is exact
  EXPECT_GT(r->frame_ms, 0);               // the turn's frame was described
  EXPECT_GE(r->turn_p99_ms, r->p99_ms);    // and that is on top of the query
  EXPECT_FALSE(fs::exists(o.dir + "/bench.db"));
}

}  // namespace
}  // namespace scadas
