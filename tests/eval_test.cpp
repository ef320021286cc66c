// scadas eval: the quick report has every section and plot; the consistency
// check passes on the unchanged tree and names the turn a policy change moves.
#include "scadas/eval/eval.hpp"

#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>

namespace scadas {
namespace {

namespace fs = std::filesystem;

const std::string kBaseline =
    std::string(SCADAS_SOURCE_DIR) + "/data/eval/consistency_baseline.json";

fs::path TempDir() {
  static fs::path dir = [] {
    fs::path d = fs::temp_directory_path() / ("scadas_eval_test_" + std::to_string(getpid()));
    fs::create_directories(d);
    return d;
  }();
  return dir;
}

// This process's scratch files (reports, copies of the recorded set) go at exit.
class RemoveTempDir : public ::testing::Environment {
 public:
  void TearDown() override {
    std::error_code ec;
    fs::remove_all(TempDir(), ec);
  }
};
const ::testing::Environment* const kRemoveTempDir =
    ::testing::AddGlobalTestEnvironment(new RemoveTempDir);

std::string Slurp(const fs::path& p) {
  std::ifstream in(p);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

struct ProcessRun {
  int code = -1;
  std::string out;
};

ProcessRun Scadas(const std::string& args) {
  std::string cmd =
      std::string(SCADAS_BINARY) + " " + args + " 2>" + (TempDir() / "stderr.txt").string();
  ProcessRun r;
  FILE* p = popen(cmd.c_str(), "r");
  char buf[4096];
  size_t n;
  while ((n = fread(buf, 1, sizeof buf, p)) > 0) r.out.append(buf, n);
  int status = pclose(p);
  r.code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  return r;
}

TEST(Eval, QuickRunWritesEveryReportSectionCsvAndPlot) {
  fs::path out = TempDir() / "quick";
  ProcessRun r = Scadas("eval --quick --out " + out.string());
  ASSERT_EQ(r.code, 0) << r.out << Slurp(TempDir() / "stderr.txt");
  std::string report = Slurp(out / "report.md");
  for (const char* heading :
       {"## 1. Speed recommendations", "## 2. Revisit consistency", "## 3. Latency per module",
        "### Against a model with fixed delays", "## 4. Tokens per module", "## 5. Vision accuracy",
        "## 6. Model answers the adequacy guard refused", "## 7. Time to the first spoken word"}) {
    EXPECT_NE(report.find(heading), std::string::npos) << heading << "\n" << report;
  }
  EXPECT_EQ(report.find("failed:"), std::string::npos) << report;
  // The paper's figures sit beside ours.
  EXPECT_NE(report.find("| highway | fog |"), std::string::npos) << report;
  for (const char* file :
       {"speed_table.png", "latency_local.png", "latency_model.png", "tokens_input.png",
        "tokens_output.png", "speed_table.csv", "revisits.csv", "latency_local.csv",
        "latency_model.csv", "tokens.csv", "adequacy.csv", "first_word.csv", "first_word.png"}) {
    std::error_code ec;
    EXPECT_GT(fs::file_size(out / file, ec), 0u) << file;
    EXPECT_FALSE(ec) << file << ": " << ec.message();
  }
  // Section 6: the recorded model is never refused; the weak model is, and
  // the driver still hears as many recommendations as on the local backend.
  std::map<std::string, std::vector<std::string>> adequacy;
  std::ifstream csv(out / "adequacy.csv");
  for (std::string line; std::getline(csv, line);) {
    std::vector<std::string> f;
    std::stringstream ss(line);
    for (std::string cell; std::getline(ss, cell, ',');) f.push_back(cell);
    if (f.size() == 8) adequacy[f[0]] = f;
  }
  const auto& recorded = adequacy["openai: recorded sessions"];
  const auto& weak = adequacy["openai: weak model on loopback"];
  const auto& local = adequacy["local backend"];
  ASSERT_TRUE(recorded.size() == 8 && weak.size() == 8 && local.size() == 8);
  for (int col : {2, 3, 5}) EXPECT_EQ(recorded[col], "0") << col;  // refiner, vision, responder
  // The actuator's one: demo.jsonl's driver asks for 90 on a 40 road, the
  // recorded model calls it and the bounds guard refuses it (as it must).
  EXPECT_LE(std::stoi(recorded[4]), 1);
  EXPECT_GT(std::stoi(weak[2]), 0);  // refiner
  EXPECT_GT(std::stoi(weak[5]), 0);  // responder
  EXPECT_EQ(weak[7], local[7]) << "recommendations with a proposal, weak model vs local";
}

// Section 2's rows, from the quick run's revisits.csv.
struct RevisitRows {
  std::map<std::string, int> visits;  // "session|backend|place|memory" -> visits
  static RevisitRows Read(const fs::path& csv) {
    RevisitRows r;
    std::ifstream in(csv);
    std::string line;
    std::getline(in, line);  // header
    while (std::getline(in, line)) {
      std::vector<std::string> f;
      std::stringstream ss(line);
      for (std::string cell; std::getline(ss, cell, ',');) f.push_back(cell);
      if (f.size() >= 5) ++r.visits[f[0] + "|" + f[1] + "|" + f[2] + "|" + f[4]];
    }
    return r;
  }
};

TEST(Eval, RevisitSectionHasTheOpenAiRecordingsAndEveryLapOfEveryPlace) {
  fs::path out = TempDir() / "quick_revisits";
  ProcessRun r = Scadas("eval --quick --out " + out.string());
  ASSERT_EQ(r.code, 0) << r.out << Slurp(TempDir() / "stderr.txt");
  RevisitRows rows = RevisitRows::Read(out / "revisits.csv");
  // The openai backend on its recorded calls, memory on and off.
  EXPECT_EQ(rows.visits["fog_revisits.jsonl|openai|hw_north@500|on"], 11);
  EXPECT_EQ(rows.visits["fog_revisits.jsonl|openai|hw_north@500|off"], 11);
  // Every lap counts at every place, with memory and without: a visit whose
  // recommendation matched the set speed left by the last place used to make
  // no proposal and drop out (downtown lost two of its four places).
  int places = 0;
  for (const auto& [key, n] : rows.visits) {
    if (key.find("-laps|local|") == std::string::npos) continue;
    ++places;
    EXPECT_EQ(n, 3) << key;  // --quick drives 3 laps
  }
  EXPECT_EQ(places, 2 * 4 * 2) << "two scenarios, four places, memory on and off";
  std::string report = Slurp(out / "report.md");
  EXPECT_NE(report.find("| revisit.jsonl | openai | e12@125 | rain | 2 | 30, 25 | 0 |"),
            std::string::npos)
      << report;
  // The ten fog returns keep one value on the openai backend too (what it
  // stores as recommended is what it proposed, so the revisit cap holds still).
  EXPECT_NE(report.find("| fog_revisits.jsonl | openai | hw_north@500 | fog | 11 | 25, 25, 25, 25, "
                        "25, 25, 25, 25, 25, 25, 25 | 0 |"),
            std::string::npos)
      << report;
  EXPECT_EQ(report.find("fell back to the local backend"), std::string::npos) << report;
}

TEST(Eval, LatencyPlotHasTheChainThePipelineAndTheMemoryRevisit) {
  fs::path out = TempDir() / "quick_latency";
  ProcessRun r = Scadas("eval --quick --out " + out.string());
  ASSERT_EQ(r.code, 0) << r.out << Slurp(TempDir() / "stderr.txt");
  std::vector<std::string> bars;
  std::ifstream dat(out / "latency_model.dat");
  for (std::string line; std::getline(dat, line);) {
    if (!line.empty() && line[0] != '#') bars.push_back(line);
  }
  ASSERT_EQ(bars.size(), 3u) << Slurp(out / "latency_model.dat");
  EXPECT_EQ(bars[0].rfind("\"paper-style sequential chain", 0), 0u) << bars[0];
  EXPECT_EQ(bars[1].rfind("\"this pipeline", 0), 0u) << bars[1];
  EXPECT_EQ(bars[2].rfind("\"revisit with memory hit", 0), 0u) << bars[2];
  // The chain waits for vision after the refiner; the pipeline runs them together.
  auto seconds = [](const std::string& bar) {
    std::string rest = bar.substr(bar.rfind('"') + 2);
    return rest.substr(0, rest.find(' '));
  };
  EXPECT_GT(std::stod(seconds(bars[0])), std::stod(seconds(bars[1])));
  // The third bar is measured exactly when the same-place turn made no vision
  // call (the remembered view); here it must, and it is the shortest.
  std::string csv = Slurp(out / "latency_model.csv");
  const std::string label = "\"scene-aware, same place again\",";  // quoted: it holds a comma
  size_t row = csv.find(label);
  ASSERT_NE(row, std::string::npos) << csv;
  row += label.size();
  std::stringstream fields(csv.substr(row, csv.find('\n', row) - row));
  std::vector<std::string> f;  // service, model_calls, vision_calls, ...
  for (std::string cell; std::getline(fields, cell, ',');) f.push_back(cell);
  ASSERT_GT(f.size(), 3u);
  ASSERT_EQ(f[0], "scene_aware");
  bool skipped_vision = f[2] == "0";
  EXPECT_EQ(seconds(bars[2]) != "?", skipped_vision) << bars[2] << "\n" << csv;
  EXPECT_TRUE(skipped_vision) << "the same place, seen again, still called vision\n" << csv;
  if (skipped_vision) {
    EXPECT_LT(std::stod(seconds(bars[2])), std::stod(seconds(bars[1])));
  }
}

TEST(EvalConsistency, UnchangedTreeMatchesTheCommittedBaseline) {
  ProcessRun r = Scadas("eval consistency --baseline " + kBaseline);
  EXPECT_EQ(r.code, 0) << r.out << Slurp(TempDir() / "stderr.txt");
  EXPECT_NE(r.out.find("consistent:"), std::string::npos) << r.out;
}

TEST(EvalConsistency, ChangedPolicyConstantFailsWithADiffNamingTheTurn) {
  std::ifstream in(kBaseline);
  nlohmann::json baseline = nlohmann::json::parse(in);
  ConsistencyOptions o;
  o.base_dir = SCADAS_SOURCE_DIR;
  o.sessions = DefaultConsistencySessions(SCADAS_SOURCE_DIR);
  o.policy.reaction_s = 3.5;  // a slower driver: shorter safe speeds in fog
  Result<nlohmann::json> now = RunConsistencySessions(o);
  ASSERT_TRUE(now.ok()) << now.status().ToString();
  std::vector<std::string> diffs = DiffConsistency(baseline, *now);
  ASSERT_FALSE(diffs.empty());
  std::string all;
  for (const auto& d : diffs) all += d + "\n";
  EXPECT_NE(all.find(".jsonl turn "), std::string::npos) << all;
  EXPECT_NE(all.find("proposal set_speed"), std::string::npos) << all;
}

TEST(EvalConsistency, CommandLineExitsOneAndPrintsTheDiffWhenABaselineDiffers) {
  std::ifstream in(kBaseline);
  nlohmann::json baseline = nlohmann::json::parse(in);
  // Move the first proposed speed of the first session with one.
  bool changed = false;
  for (auto& s : baseline["sessions"]) {
    for (auto& t : s["turns"]) {
      if (!changed && t["proposal"].is_object() && t["proposal"]["arguments"].contains("speed")) {
        t["proposal"]["arguments"]["speed"] = t["proposal"]["arguments"]["speed"].get<int>() + 5;
        changed = true;
      }
    }
  }
  ASSERT_TRUE(changed);
  fs::path edited = TempDir() / "edited_baseline.json";
  std::ofstream(edited) << baseline.dump(1);
  ProcessRun r = Scadas("eval consistency --baseline " + edited.string());
  EXPECT_EQ(r.code, 1) << r.out;
  EXPECT_NE(r.out.find("INCONSISTENT: 1 difference"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find(" turn "), std::string::npos) << r.out;
}

// --- the openai backend on the recorded session set -------------------------

const std::string kOpenAiBaseline =
    std::string(SCADAS_SOURCE_DIR) + "/data/eval/consistency_baseline_openai.json";

nlohmann::json ReadJson(const std::string& path) {
  std::ifstream in(path);
  return nlohmann::json::parse(in);
}

ConsistencyOptions OpenAiOptions(const std::string& root) {
  ConsistencyOptions o;
  o.base_dir = root;
  o.sessions = DefaultConsistencySessions(root);
  o.backend = "openai";
  o.recordings_dir = DefaultRecordingsDir(root);
  o.without_memory_too = true;
  return o;
}

std::string Lines(const std::vector<std::string>& v) {
  std::string all;
  for (const auto& d : v) all += d + "\n";
  return all;
}

TEST(EvalConsistencyOpenAi, RecordedSetReplaysOfflineAndMatchesItsBaseline) {
  ProcessRun r = Scadas("--backend openai eval consistency --baseline " + kOpenAiBaseline);
  EXPECT_EQ(r.code, 0) << r.out << Slurp(TempDir() / "stderr.txt");
  nlohmann::json baseline = ReadJson(kOpenAiBaseline);
  // Every session of the set, with and without memory, was compared.
  EXPECT_NE(r.out.find("consistent: " + std::to_string(baseline["sessions"].size()) + " sessions"),
            std::string::npos)
      << r.out;
  EXPECT_GE(baseline["sessions"].size(), 12u);
  // Replayed, not recomputed: every turn but the one the guard refuses on
  // purpose (a driver asking for 90 on a 40 road) took the model's answer.
  int fallbacks = 0, turns = 0;
  for (const auto& session : baseline["sessions"]) {
    for (const auto& t : session["turns"]) {
      ++turns;
      fallbacks += t.contains("fallbacks");
    }
  }
  EXPECT_GE(turns, 144);
  EXPECT_EQ(fallbacks, 2) << "demo.jsonl turn 13, with and without memory";
}

TEST(EvalConsistencyOpenAi, ChangedPolicyConstantFailsWithADiffNamingTheTurn) {
  ConsistencyOptions o = OpenAiOptions(SCADAS_SOURCE_DIR);
  o.policy.reaction_s = 3.5;  // a slower driver: shorter safe speeds in fog
  Result<nlohmann::json> now = RunConsistencySessions(o);
  ASSERT_TRUE(now.ok()) << now.status().ToString();
  std::string all = Lines(DiffConsistency(ReadJson(kOpenAiBaseline), *now));
  // The responder's prompt carries the policy's ceiling, so the recording has
  // no answer for it: the turn says so, and the on-board answer moved.
  EXPECT_NE(all.find("fog_revisits.jsonl turn 1 (line 4 "), std::string::npos) << all;
  EXPECT_NE(all.find("proposal set_speed{\"speed\":25} -> set_speed{\"speed\":20}"),
            std::string::npos)
      << all;
  EXPECT_NE(all.find("fell back, responder: "), std::string::npos) << all;
  EXPECT_NE(all.find("the recording has no answer to this responder request"), std::string::npos)
      << all;
}

fs::path CopyOfRecordings() {
  fs::path copy = TempDir() / "recorded_copy";
  fs::remove_all(copy);
  fs::copy(DefaultRecordingsDir(SCADAS_SOURCE_DIR), copy, fs::copy_options::recursive);
  return copy;
}

TEST(EvalConsistencyOpenAi, ChangedRecordingFailsOnTheCommandLineNamingTheTurn) {
  fs::path copy = CopyOfRecordings();
  // The model's first recommendation in paper_example (30 MPH) now says 25.
  int edited = 0;
  for (const auto& e : fs::directory_iterator(copy / "paper_example" / "memory")) {
    if (e.path().filename().string().rfind("responder-", 0) != 0) continue;
    nlohmann::json j = ReadJson(e.path().string());
    std::string content = j["response"]["content"];
    size_t at = content.find("\"speed\":30}");
    if (at == std::string::npos) continue;
    content.replace(at, 11, "\"speed\":25}");
    // The reply says the value too (else the adequacy guard refuses it).
    for (size_t w = content.find("30 MPH"); w != std::string::npos; w = content.find("30 MPH"))
      content.replace(w, 6, "25 MPH");
    j["response"]["content"] = content;
    std::ofstream(e.path()) << j.dump(1);
    ++edited;
  }
  ASSERT_EQ(edited, 1);
  ProcessRun r = Scadas("--backend openai eval consistency --recordings " + copy.string() +
                        " --baseline " + kOpenAiBaseline);
  EXPECT_EQ(r.code, 1) << r.out << Slurp(TempDir() / "stderr.txt");
  EXPECT_NE(r.out.find("INCONSISTENT"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("data/sessions/paper_example.jsonl turn 1 (line 1 \"Could you recommend a "
                       "safe speed for this road?\"): proposal set_speed{\"speed\":30} -> "
                       "set_speed{\"speed\":25}"),
            std::string::npos)
      << r.out;
  EXPECT_NE(r.out.find("paper_example.jsonl turn 2 (line 2 \"Yes, go ahead.\"): command "
                       "set_speed{\"speed\":30} ok -> set_speed{\"speed\":25} ok"),
            std::string::npos)
      << r.out;
  // Only the memory run read the edited file.
  EXPECT_EQ(r.out.find("paper_example.jsonl --no-memory turn"), std::string::npos) << r.out;
}

std::map<std::string, std::string> FilesUnder(const fs::path& dir) {
  std::map<std::string, std::string> files;
  for (const auto& e : fs::recursive_directory_iterator(dir)) {
    if (e.is_regular_file() && e.path().extension() == ".json")
      files[fs::relative(e.path(), dir).generic_string()] = Slurp(e.path());
  }
  return files;
}

TEST(EvalConsistencyOpenAi, RecordingTheSetAgainWritesTheCommittedFilesByteForByte) {
  // Nothing recorded may depend on the time, the machine, the checkout's path
  // or the order side-by-side calls finished in: recording again (twice, to
  // shake out thread timing) must give exactly the committed files. If a
  // prompt or the policy changed on purpose, re-record: see
  // data/eval/recorded/README.md.
  std::map<std::string, std::string> committed =
      FilesUnder(DefaultRecordingsDir(SCADAS_SOURCE_DIR));
  ASSERT_GT(committed.size(), 200u);
  for (int round = 0; round < 2; ++round) {
    fs::path out = TempDir() / ("rerecorded" + std::to_string(round));
    fs::remove_all(out);
    RecordOptions o;
    o.sessions = DefaultConsistencySessions(SCADAS_SOURCE_DIR);
    o.out_dir = out.string();
    o.fake_model = true;
    Result<RecordSummary> s = RecordSessions(o);
    ASSERT_TRUE(s.ok()) << s.status().ToString();
    EXPECT_EQ(s->runs, 2 * static_cast<int>(o.sessions.size()));  // with and without memory
    std::map<std::string, std::string> again = FilesUnder(out);
    EXPECT_EQ(again.size(), committed.size());
    for (const auto& [name, text] : committed) {
      auto it = again.find(name);
      if (it == again.end()) {
        ADD_FAILURE() << name << " was not recorded again";
      } else if (it->second != text) {
        ADD_FAILURE() << name << " differs when recorded again";
      }
    }
  }
}

TEST(EvalConsistencyOpenAi, ACopyOfTheTreeElsewhereReplaysTheSame) {
  // A fresh clone: sessions, frames and recordings at another absolute path.
  fs::path root = TempDir() / "elsewhere" / "checkout";
  fs::remove_all(root.parent_path());
  for (const char* dir : {"data/sessions", "data/frames", "data/eval/recorded"}) {
    fs::create_directories(root / dir);
    fs::copy(fs::path(SCADAS_SOURCE_DIR) / dir, root / dir, fs::copy_options::recursive);
  }
  Result<nlohmann::json> now = RunConsistencySessions(OpenAiOptions(root.string()));
  ASSERT_TRUE(now.ok()) << now.status().ToString();
  std::vector<std::string> diffs = DiffConsistency(ReadJson(kOpenAiBaseline), *now);
  EXPECT_TRUE(diffs.empty()) << Lines(diffs);
}

}  // namespace
}  // namespace scadas
