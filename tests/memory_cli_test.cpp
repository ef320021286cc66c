// `scadas` with a scene memory, as separate processes on one --memory file.
#include <gtest/gtest.h>
#include <sys/wait.h>

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <vector>

namespace {

namespace fs = std::filesystem;

struct Outcome {
  int code = -1;
  std::string out;
  std::string err;
  std::vector<nlohmann::json> lines() const {
    std::vector<nlohmann::json> v;
    std::istringstream in(out);
    std::string l;
    while (std::getline(in, l)) {
      if (!l.empty() && l[0] == '{') v.push_back(nlohmann::json::parse(l));
    }
    return v;
  }
};

class MemoryCli : public ::testing::Test {
 protected:
  void SetUp() override {
    std::string tmpl = (fs::temp_directory_path() / "scadas-memory-cli-XXXXXX").string();
    dir_ = mkdtemp(tmpl.data());
    db_ = dir_ + "/memory.db";
  }
  void TearDown() override {
    std::error_code ec;
    fs::remove_all(dir_, ec);
  }

  Outcome Scadas(const std::string& args) {
    Outcome r;
    std::string err = dir_ + "/stderr.txt";
    std::string cmd =
        std::string("cd ") + SCADAS_SOURCE_DIR + " && " + SCADAS_BINARY + " " + args + " 2>" + err;
    FILE* p = popen(cmd.c_str(), "r");
    char buf[4096];
    size_t n;
    while ((n = fread(buf, 1, sizeof buf, p)) > 0) r.out.append(buf, n);
    int status = pclose(p);
    r.code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
    std::ifstream e(err);
    std::stringstream ss;
    ss << e.rdbuf();
    r.err = ss.str();
    return r;
  }

  std::string dir_, db_;
};

double Speed(const nlohmann::json& turn) {
  return turn["proposal"]["arguments"]["speed"].get<double>();
}

TEST_F(MemoryCli, TheReturnVisitInASecondProcessGetsTheDriversValueAndSaysWhy) {
  Outcome first = Scadas("--memory " + db_ + " replay data/sessions/revisit.jsonl --json");
  ASSERT_EQ(first.code, 0) << first.err;
  std::vector<nlohmann::json> t = first.lines();
  ASSERT_EQ(t.size(), 8u);
  EXPECT_EQ(Speed(t[0]), 30);
  EXPECT_EQ(t[1]["command"]["arguments"]["speed"], 25);
  EXPECT_EQ(Speed(t[4]), 25);
  EXPECT_NE(t[4]["response"].get<std::string>().find("Last time here in rain you chose 25 MPH"),
            std::string::npos);
  EXPECT_EQ(t[6]["response"], "Last time here in rain you chose 25 MPH, just now.");

  Outcome second = Scadas("replay data/sessions/revisit_return.jsonl --json --memory " + db_);
  ASSERT_EQ(second.code, 0) << second.err;
  std::vector<nlohmann::json> r = second.lines();
  ASSERT_EQ(r.size(), 2u);
  EXPECT_EQ(Speed(r[0]), 25);
  EXPECT_NE(r[0]["response"].get<std::string>().find("Last time here in rain you chose 25 MPH"),
            std::string::npos)
      << r[0]["response"];
  ASSERT_FALSE(r[0]["context"]["memory"].empty());
  EXPECT_EQ(r[0]["context"]["memory"][0]["confirmed_speed_mph"], 25);
  EXPECT_TRUE(r[0]["context"]["memory"][0]["same_place"].get<bool>());
  EXPECT_EQ(r[1]["command"]["ok"], true);

  // Without memory the return visit is the policy's 30 again.
  Outcome off = Scadas("--no-memory replay data/sessions/revisit_return.jsonl --json");
  ASSERT_EQ(off.code, 0) << off.err;
  EXPECT_EQ(Speed(off.lines().at(0)), 30);
}

// The return proposals of data/sessions/fog_revisits.jsonl (ten passes, one fog bank).
std::vector<int> FogReturns(const Outcome& r) {
  std::vector<int> v;
  for (const nlohmann::json& t : r.lines()) {
    if (!t["proposal"].is_null() && t["context"]["telemetry"]["edge"] == "hw_north") {
      v.push_back(static_cast<int>(Speed(t)));
    }
  }
  if (!v.empty()) v.erase(v.begin());  // the first pass precedes any decision
  return v;
}

TEST_F(MemoryCli, TenFogRevisitsGiveOneValueWithMemoryAndWanderWithout) {
  Outcome with = Scadas("--memory " + db_ + " replay data/sessions/fog_revisits.jsonl --json");
  ASSERT_EQ(with.code, 0) << with.err;
  Outcome without = Scadas("--no-memory replay data/sessions/fog_revisits.jsonl --json");
  ASSERT_EQ(without.code, 0) << without.err;
  std::vector<int> a = FogReturns(with), b = FogReturns(without);
  ASSERT_EQ(a.size(), 10u);
  ASSERT_EQ(b.size(), 10u);
  auto spread = [](const std::vector<int>& v) {
    return *std::max_element(v.begin(), v.end()) - *std::min_element(v.begin(), v.end());
  };
  std::cout << "[ figures  ] fog revisits: spread " << spread(a) << " mph with memory, "
            << spread(b) << " mph without\n";
  EXPECT_EQ(spread(a), 0);
  // The driver chose 30 where 25 was recommended: every return offers the
  // recommended 25 and says why (the agent never proposes above what it
  // recommended there); the driver can still ask for 30.
  EXPECT_EQ(a.front(), 25);
  bool said = false;
  for (const nlohmann::json& t : with.lines()) {
    said = said ||
           t["response"].get<std::string>().find(
               "you chose 30 MPH, more than I suggest in these conditions") != std::string::npos;
  }
  EXPECT_TRUE(said) << "no return visit said why it offers 25, not the driver's 30";
  EXPECT_EQ(spread(b), 10);  // on a wet road (fog) the estimate wanders over two steps
}

// data/sessions/fog_revisit_frames.jsonl: one foggy place on three laps with
// rendered camera frames, then the fog lifts there.
TEST_F(MemoryCli, ARevisitThatLooksTheSameSkipsVisionAndAChangedViewIsReadAgain) {
  Outcome r = Scadas("--memory " + db_ + " replay data/sessions/fog_revisit_frames.jsonl --json");
  ASSERT_EQ(r.code, 0) << r.err;
  std::vector<nlohmann::json> t = r.lines();
  ASSERT_EQ(t.size(), 7u);
  auto source = [](const nlohmann::json& turn) {
    return turn["context"].value("scene_source", std::string());
  };
  EXPECT_EQ(source(t[0]), "vision");
  EXPECT_TRUE(t[0]["modules"].contains("vision"));
  for (int lap : {3, 5}) {
    EXPECT_EQ(source(t[lap]), "memory") << t[lap].dump();
    EXPECT_FALSE(t[lap]["modules"].contains("vision")) << "vision ran on a remembered view";
    EXPECT_EQ(t[lap]["context"]["scene"]["weather"], "fog");
    EXPECT_NE(t[lap]["response"].get<std::string>().find("you chose 30 MPH"), std::string::npos);
  }
  // The fog has lifted at the same place: the camera is read again.
  EXPECT_EQ(source(t[6]), "vision");
  EXPECT_EQ(t[6]["context"]["scene"]["weather"], "clear");
  EXPECT_NE(t[6]["response"].get<std::string>().find("worked it out again"), std::string::npos);

  // --always-look: vision every time, same answers.
  Outcome look = Scadas("--always-look --memory " + db_ + ".look" +
                        " replay data/sessions/fog_revisit_frames.jsonl --json");
  ASSERT_EQ(look.code, 0) << look.err;
  std::vector<nlohmann::json> l = look.lines();
  ASSERT_EQ(l.size(), 7u);
  for (int lap : {3, 5}) EXPECT_EQ(source(l[lap]), "vision");
  // Text mode says when the scene came from memory.
  Outcome text = Scadas("--memory " + db_ + ".text replay data/sessions/fog_revisit_frames.jsonl");
  EXPECT_NE(text.out.find("[scene from memory"), std::string::npos) << text.out;
}

TEST_F(MemoryCli, AuditStatsAndRebuildIndex) {
  ASSERT_EQ(Scadas("--memory " + db_ + " replay data/sessions/revisit.jsonl").code, 0);
  Outcome audit = Scadas("--memory " + db_ + " memory audit --weather rain --json");
  ASSERT_EQ(audit.code, 0) << audit.err;
  std::vector<nlohmann::json> rows = audit.lines();
  ASSERT_EQ(rows.size(), 2u);
  EXPECT_EQ(rows[0]["decision"], "accepted");
  EXPECT_EQ(rows[0]["final_mph"], 25);
  EXPECT_EQ(rows[1]["decision"], "modified");
  EXPECT_EQ(rows[1]["recommended_mph"], 30);
  EXPECT_EQ(Scadas("--memory " + db_ + " memory audit --road highway --json").lines().size(), 0u);
  EXPECT_EQ(Scadas("--memory " + db_ + " memory audit --since 1d --json").lines().size(), 3u);
  EXPECT_EQ(Scadas("--memory " + db_ + " memory audit --since 2999-01-01 --json").lines().size(),
            0u);
  Outcome text = Scadas("--memory " + db_ + " memory audit");
  EXPECT_NE(text.out.find("modified"), std::string::npos);
  EXPECT_NE(Scadas("--memory " + db_ + " memory audit --weather hail").code, 0);

  fs::remove(db_ + ".faiss");
  Outcome stats = Scadas("--memory " + db_ + " memory stats --json");
  ASSERT_EQ(stats.code, 0) << stats.err;
  nlohmann::json s = stats.lines().at(0);
  EXPECT_EQ(s["scenes"], 3);
  EXPECT_EQ(s["confirmations"], 3);
  EXPECT_EQ(s["commands"], 3);
  EXPECT_EQ(s["index"], "flat");
  EXPECT_EQ(s["index_rows"], 3);
  EXPECT_EQ(s["last_rebuild_reason"], "index missing");
  EXPECT_GT(s["db_bytes"].get<long long>(), 0);

  Outcome rebuilt = Scadas("--memory " + db_ + " memory rebuild-index --json");
  ASSERT_EQ(rebuilt.code, 0) << rebuilt.err;
  EXPECT_EQ(rebuilt.lines().at(0)["last_rebuild_reason"], "requested");
  Outcome plain = Scadas("--memory " + db_ + " memory stats");
  EXPECT_NE(plain.out.find("3 scenes"), std::string::npos) << plain.out;
}

// Two drivers of one car, as two processes each: the audit shows the
// driver at the wheel their own rows alone, and stats counts both.
TEST_F(MemoryCli, AuditShowsOnlyTheGivenDriversRowsAndStatsCountsTheDrivers) {
  const std::string mem = "--memory " + db_;
  ASSERT_EQ(Scadas(mem + " --driver alice replay data/sessions/revisit.jsonl").code, 0);
  ASSERT_EQ(
      Scadas(mem + " --driver bob --vehicle family-car replay data/sessions/revisit.jsonl").code,
      0);
  for (const char* driver : {"alice", "bob"}) {
    Outcome audit = Scadas(mem + " --driver " + driver + " memory audit --json");
    ASSERT_EQ(audit.code, 0) << audit.err;
    std::vector<nlohmann::json> rows = audit.lines();
    ASSERT_EQ(rows.size(), 3u) << driver << ": " << audit.out;
    for (const nlohmann::json& r : rows) EXPECT_EQ(r["driver"], driver) << r.dump();
  }
  Outcome text = Scadas("memory audit " + mem + " --driver bob");
  EXPECT_NE(text.out.find(" bob "), std::string::npos) << text.out;
  EXPECT_EQ(text.out.find("alice"), std::string::npos) << text.out;
  EXPECT_EQ(Scadas(mem + " --driver carol memory audit --json").lines().size(), 0u);
  EXPECT_EQ(Scadas(mem + " memory audit --json").lines().size(), 0u);  // the default driver's
  std::ofstream(dir_ + "/config.toml") << "driver = \"bob\"\n";
  std::vector<nlohmann::json> configured =
      Scadas(mem + " --config " + dir_ + "/config.toml memory audit --json").lines();
  ASSERT_EQ(configured.size(), 3u);
  EXPECT_EQ(configured[0]["driver"], "bob");

  nlohmann::json s = Scadas(mem + " memory stats --json").lines().at(0);
  EXPECT_EQ(s["drivers"], 2);
  EXPECT_EQ(s["scenes"], 6);
  const std::string vehicle = s["vehicle_id"];
  EXPECT_EQ(vehicle.size(), 16u);  // alice's run created the file: a random id
  Outcome plain = Scadas(mem + " memory stats");
  EXPECT_NE(plain.out.find("2 (this vehicle: " + vehicle + ")"), std::string::npos) << plain.out;
}

TEST_F(MemoryCli, ADriverOrVehicleThatIsNotAPlainIdIsRefusedNamingTheFlag) {
  for (const std::string& bad :
       std::vector<std::string>{"'al ice'", "''", "'a/b'", std::string(65, 'x')}) {
    Outcome r = Scadas("--memory " + db_ + " --driver " + bad + " memory audit");
    EXPECT_EQ(r.code, 2) << bad;
    EXPECT_NE(r.err.find("--driver"), std::string::npos) << bad << ": " << r.err;
    EXPECT_NE(r.err.find("1-64 letters, digits"), std::string::npos) << bad << ": " << r.err;
  }
  Outcome v = Scadas("--memory " + db_ + " --vehicle 'car #1' memory stats");
  EXPECT_EQ(v.code, 2);
  EXPECT_NE(v.err.find("--vehicle"), std::string::npos) << v.err;
  EXPECT_FALSE(fs::exists(db_));  // refused before anything was opened
  Outcome ok = Scadas("--memory " + db_ + " --driver A.b_c-9 memory audit --json");
  EXPECT_EQ(ok.code, 0) << ok.err;
}

TEST_F(MemoryCli, ACorruptDatabaseIsAClearErrorAndStaysAsItWas) {
  {
    std::ofstream f(db_, std::ios::binary);
    f << std::string(4096, 'x');
  }
  Outcome r = Scadas("--memory " + db_ + " replay data/sessions/revisit.jsonl");
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find("is not a scadas memory database or is corrupt"), std::string::npos)
      << r.err;
  EXPECT_TRUE(r.out.empty());
  EXPECT_EQ(fs::file_size(db_), 4096u);
  EXPECT_EQ(Scadas("--memory " + db_ + " memory stats").code, 2);
}

TEST_F(MemoryCli, TheDefaultDatabaseLivesUnderXdgDataHome) {
  std::string env = "XDG_DATA_HOME=" + dir_ + "/xdg ";
  std::string cmd_env = std::string("env ") + env + SCADAS_BINARY;
  FILE* p = popen((std::string("cd ") + SCADAS_SOURCE_DIR + " && " + cmd_env +
                   " replay data/sessions/revisit_return.jsonl >/dev/null 2>&1")
                      .c_str(),
                  "r");
  EXPECT_EQ(pclose(p), 0);
  EXPECT_TRUE(fs::exists(dir_ + "/xdg/scadas/memory.db"));
}

TEST_F(MemoryCli, BenchPrintsTheDesignFields) {
  Outcome r = Scadas("memory bench --rows 2000 --queries 200 --json --dir " + dir_ + "/bench");
  ASSERT_EQ(r.code, 0) << r.err;
  nlohmann::json b = r.lines().at(0);
  std::cout << "[ figures  ] " << b.dump() << "\n";
  for (const char* k :
       {"rows", "insert_per_s", "p50_ms", "p99_ms", "recall_at_10", "rss_mb", "index"}) {
    EXPECT_TRUE(b.contains(k)) << k;
  }
  EXPECT_EQ(b["rows"], 2000);
  EXPECT_EQ(b["index"], "flat");
  // A long run shows where it is, on stderr (stdout is the JSON alone).
  EXPECT_EQ(r.lines().size(), 1u) << r.out;
  for (const char* phase : {"inserting rows 50% (1000 / 2000)", "building the index",
                            "querying 100% (200 / 200)", "checking recall"}) {
    EXPECT_NE(r.err.find(phase), std::string::npos) << phase << " missing from: " << r.err;
  }
}

}  // namespace
