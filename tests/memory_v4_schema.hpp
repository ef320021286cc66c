// The scene memory's tables as schema version 4 had them (before drivers),
// for the tests that build an old database by hand and check it migrates,
// and ExecSql to build it with.
#pragma once

#include <gtest/gtest.h>
#include <sqlite3.h>

#include <string>

namespace scadas::testing {

// Runs `sql` on the SQLite file at `path` (a test failure if it fails).
inline void ExecSql(const std::string& path, const char* sql) {
  sqlite3* h = nullptr;
  ASSERT_EQ(sqlite3_open(path.c_str(), &h), SQLITE_OK);
  ASSERT_EQ(sqlite3_exec(h, sql, nullptr, nullptr, nullptr), SQLITE_OK) << sqlite3_errmsg(h);
  sqlite3_close(h);
}

inline constexpr const char* kMemorySchemaV4 = R"sql(
CREATE TABLE meta(key TEXT PRIMARY KEY, value TEXT NOT NULL);
CREATE TABLE scenes(id INTEGER PRIMARY KEY, time TEXT NOT NULL, session TEXT NOT NULL DEFAULT '',
  route TEXT NOT NULL DEFAULT '', edge TEXT NOT NULL DEFAULT '', lane INTEGER NOT NULL DEFAULT 0,
  pos_m REAL NOT NULL DEFAULT 0, road_type TEXT NOT NULL, weather TEXT NOT NULL, visibility_m REAL,
  traffic TEXT NOT NULL, light TEXT NOT NULL, description TEXT NOT NULL DEFAULT '',
  embedding BLOB NOT NULL, embedding_version INTEGER NOT NULL,
  pos_bucket INTEGER NOT NULL DEFAULT 0, image_desc BLOB, image_desc_version INTEGER NOT NULL DEFAULT 0,
  view_sig BLOB, view_sig_version INTEGER NOT NULL DEFAULT 0);
CREATE TABLE recommendations(id INTEGER PRIMARY KEY, scene_id INTEGER NOT NULL, time TEXT NOT NULL,
  function TEXT, arguments TEXT, speed_mph REAL, reason TEXT NOT NULL DEFAULT '');
CREATE TABLE confirmations(id INTEGER PRIMARY KEY, recommendation_id INTEGER NOT NULL,
  time TEXT NOT NULL, decision TEXT NOT NULL, final_speed_mph REAL);
CREATE TABLE commands(id INTEGER PRIMARY KEY, recommendation_id INTEGER, time TEXT NOT NULL,
  function TEXT NOT NULL, arguments TEXT NOT NULL, ok INTEGER NOT NULL, error TEXT NOT NULL DEFAULT '');
CREATE INDEX recommendations_scene ON recommendations(scene_id);
CREATE INDEX confirmations_recommendation ON confirmations(recommendation_id);
CREATE INDEX scenes_anchor ON scenes(edge, pos_bucket, pos_m);
CREATE INDEX scenes_weather ON scenes(weather, time);
CREATE INDEX commands_recommendation ON commands(recommendation_id);
)sql";

}  // namespace scadas::testing
