// scadas eval: the quick report has every section and plot; the consistency
// check passes on the unchanged tree and names the turn a policy change moves.
#include "scadas/eval.hpp"

#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>

namespace scadas {
namespace {

namespace fs = std::filesystem;

const std::string kBaseline = std::string(SCADAS_SOURCE_DIR) + "/data/eval/consistency_baseline.json";

fs::path TempDir() {
  static fs::path dir = [] {
    fs::path d = fs::temp_directory_path() / ("scadas_eval_test_" + std::to_string(getpid()));
    fs::create_directories(d);
    return d;
  }();
  return dir;
}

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
  std::string cmd = std::string(SCADAS_BINARY) + " " + args + " 2>" +
                    (TempDir() / "stderr.txt").string();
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
        "### Against a model with fixed delays", "## 4. Tokens per module",
        "## 5. Vision accuracy"}) {
    EXPECT_NE(report.find(heading), std::string::npos) << heading << "\n" << report;
  }
  EXPECT_EQ(report.find("failed:"), std::string::npos) << report;
  // The paper's figures sit beside ours.
  EXPECT_NE(report.find("| highway | fog |"), std::string::npos) << report;
  for (const char* file : {"speed_table.png", "latency_local.png", "tokens_input.png",
                           "tokens_output.png", "speed_table.csv", "revisits.csv",
                           "latency_local.csv", "latency_model.csv", "tokens.csv"}) {
    std::error_code ec;
    EXPECT_GT(fs::file_size(out / file, ec), 0u) << file;
    EXPECT_FALSE(ec) << file << ": " << ec.message();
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

}  // namespace
}  // namespace scadas
