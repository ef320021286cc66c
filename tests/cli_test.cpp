// The scadas command line as a user runs it: real process, real files.
#include <gtest/gtest.h>
#include <sys/wait.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <vector>

namespace {

namespace fs = std::filesystem;

struct ProcessResult {
  int code = -1;
  std::string out;
  std::string err;
  std::vector<nlohmann::json> JsonLines() const {
    std::vector<nlohmann::json> v;
    std::istringstream in(out);
    for (std::string l; std::getline(in, l);) v.push_back(nlohmann::json::parse(l));
    return v;
  }
};

fs::path TempDir() {
  static fs::path dir = [] {
    fs::path d = fs::temp_directory_path() / ("scadas_cli_test_" + std::to_string(getpid()));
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

// Runs `scadas ARGS` with optional stdin text, with a scene memory of its own
// under a fresh XDG_DATA_HOME so no earlier run's decisions leak in.
ProcessResult Scadas(const std::string& args, const std::string& input = "") {
  fs::path in = TempDir() / "stdin.txt", err = TempDir() / "stderr.txt";
  fs::path data = TempDir() / "xdg";
  fs::remove_all(data);
  setenv("XDG_DATA_HOME", data.c_str(), 1);
  // Nor a config file of the machine's user (~/.config/scadas/config.toml).
  setenv("XDG_CONFIG_HOME", (TempDir() / "xdg-config").c_str(), 1);
  std::ofstream(in) << input;
  std::string cmd =
      std::string(SCADAS_BINARY) + " " + args + " < " + in.string() + " 2> " + err.string();
  ProcessResult r;
  FILE* p = popen(cmd.c_str(), "r");
  char buf[4096];
  size_t n;
  while ((n = fread(buf, 1, sizeof buf, p)) > 0) r.out.append(buf, n);
  int status = pclose(p);
  r.code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  r.err = Slurp(err);
  return r;
}

std::string Write(const std::string& name, const std::string& text) {
  fs::path p = TempDir() / name;
  std::ofstream(p) << text;
  return p.string();
}

int Lines(const std::string& s) {
  int n = 0;
  for (char c : s) n += c == '\n';
  return n;
}

const std::string kPaper = std::string(SCADAS_SOURCE_DIR) + "/data/sessions/paper_example.jsonl";

TEST(Cli, ReplayOfThePaperExamplePrintsThreeTraces) {
  ProcessResult r = Scadas("replay " + kPaper + " --json");
  ASSERT_EQ(r.code, 0) << r.err;
  auto lines = r.JsonLines();
  ASSERT_EQ(lines.size(), 3u);
  const auto& first = lines[0];
  EXPECT_EQ(first["metadata"]["intent"], "recommend_speed");
  EXPECT_EQ(first["metadata"]["sensing_required"], true);
  ASSERT_EQ(first["proposal"]["name"], "set_speed");
  int speed = first["proposal"]["arguments"]["speed"].get<int>();
  std::string said = std::to_string(speed) + " MPH";
  EXPECT_NE(first["response"].get<std::string>().find(said), std::string::npos);
  EXPECT_NE(first["response"].get<std::string>().find("apply"), std::string::npos);
  const auto& second = lines[1];
  EXPECT_EQ(second["metadata"]["intent"], "confirm");
  EXPECT_EQ(second["metadata"]["actuation_required"], true);
  EXPECT_EQ(second["command"]["name"], "set_speed");
  EXPECT_EQ(second["command"]["ok"], true);
  EXPECT_EQ(second["command"]["arguments"]["speed"].get<int>(), speed);
  EXPECT_NE(lines[2]["response"].get<std::string>().find("set speed is " + said),
            std::string::npos);
  EXPECT_EQ(lines[2]["context"]["telemetry"]["set_speed_mph"].get<int>(), speed);
}

TEST(Cli, TextReplayShowsTheDialogue) {
  ProcessResult r = Scadas("replay " + kPaper);
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.out.find("you>    Yes, go ahead."), std::string::npos);
  EXPECT_NE(r.out.find("Speed has been set to"), std::string::npos);
}

TEST(Cli, BadFlagIsOneLineAndExitTwo) {
  ProcessResult r = Scadas("replay " + kPaper + " --bogus");
  EXPECT_EQ(r.code, 2);
  EXPECT_EQ(Lines(r.err), 1) << r.err;
  EXPECT_NE(r.err.find("--bogus"), std::string::npos) << r.err;
}

// Without a subcommand CLI11 only says one is required; the error names what
// it could not place instead.
TEST(Cli, ABadWordOrFlagBeforeTheSubcommandIsNamed) {
  ProcessResult flag = Scadas("--bogus");
  EXPECT_EQ(flag.code, 2);
  EXPECT_NE(flag.err.find("unknown option '--bogus'"), std::string::npos) << flag.err;
  ProcessResult word = Scadas("--memory /tmp/x.db fly");
  EXPECT_EQ(word.code, 2);
  EXPECT_NE(word.err.find("unknown subcommand 'fly'"), std::string::npos) << word.err;
  ProcessResult none = Scadas("--memory /tmp/x.db");
  EXPECT_EQ(none.code, 2);
  EXPECT_NE(none.err.find("subcommand is required"), std::string::npos) << none.err;
}

// The config file is the lowest layer: flags, then environment, then file.
TEST(Cli, ConfigFileSetsOptionsBelowFlagsAndEnvironment) {
  std::string set40 = Write("set40.jsonl", "{\"utterance\": \"set speed to 40\"}\n");
  std::string metric = Write("metric.toml", "# mine\nunits = \"metric\"\n");
  ProcessResult from_file = Scadas("--config " + metric + " replay " + set40);
  ASSERT_EQ(from_file.code, 0) << from_file.err;
  EXPECT_NE(from_file.out.find("40 km/h"), std::string::npos) << from_file.out;
  ProcessResult flag_wins = Scadas("--config " + metric + " --units imperial replay " + set40);
  EXPECT_NE(flag_wins.out.find("40 MPH"), std::string::npos) << flag_wins.out;

  // The default file under $XDG_CONFIG_HOME is read when it exists.
  fs::create_directories(TempDir() / "xdg-config" / "scadas");
  fs::copy_file(metric, TempDir() / "xdg-config" / "scadas" / "config.toml",
                fs::copy_options::overwrite_existing);
  ProcessResult by_default = Scadas("replay " + set40);
  fs::remove(TempDir() / "xdg-config" / "scadas" / "config.toml");
  EXPECT_NE(by_default.out.find("40 km/h"), std::string::npos) << by_default.out;

  // The environment beats the file: SCADAS_BACKEND=local over backend = "openai"
  // (which, with no key or server configured, would fail).
  for (const char* v : {"OPENAI_API_KEY", "OPENAI_BASE_URL", "AZURE_OPENAI_ENDPOINT"}) unsetenv(v);
  std::string openai = Write("openai.toml", "backend = \"openai\"\n");
  ProcessResult file_only = Scadas("--config " + openai + " replay " + set40);
  EXPECT_EQ(file_only.code, 2);
  EXPECT_NE(file_only.err.find("OPENAI_API_KEY"), std::string::npos) << file_only.err;
  setenv("SCADAS_BACKEND", "local", 1);
  ProcessResult env_wins = Scadas("--config " + openai + " replay " + set40);
  unsetenv("SCADAS_BACKEND");
  EXPECT_EQ(env_wins.code, 0) << env_wins.err;
}

TEST(Cli, ABadConfigFileIsNamedAndRunsNothing) {
  std::string set40 = Write("set40.jsonl", "{\"utterance\": \"set speed to 40\"}\n");
  ProcessResult typo =
      Scadas("--config " + Write("typo.toml", "unitz = \"metric\"\n") + " replay " + set40);
  EXPECT_EQ(typo.code, 2);
  EXPECT_TRUE(typo.out.empty()) << typo.out;
  EXPECT_NE(typo.err.find("unitz"), std::string::npos) << typo.err;
  ProcessResult missing = Scadas("--config /nonexistent/scadas.toml replay " + set40);
  EXPECT_EQ(missing.code, 2);
  EXPECT_NE(missing.err.find("/nonexistent/scadas.toml"), std::string::npos) << missing.err;
  setenv("SCADAS_CONFIG", "/nonexistent/env.toml", 1);
  ProcessResult env_missing = Scadas("replay " + set40);
  unsetenv("SCADAS_CONFIG");
  EXPECT_EQ(env_missing.code, 2);
  EXPECT_NE(env_missing.err.find("/nonexistent/env.toml"), std::string::npos) << env_missing.err;
}

TEST(Cli, BadUnitsValueIsRefused) {
  ProcessResult r = Scadas("--units furlongs replay " + kPaper);
  EXPECT_EQ(r.code, 2);
  EXPECT_EQ(Lines(r.err), 1) << r.err;
  EXPECT_NE(r.err.find("furlongs"), std::string::npos) << r.err;
}

TEST(Cli, MissingReplayFileIsNamed) {
  ProcessResult r = Scadas("replay /nonexistent/session.jsonl");
  EXPECT_EQ(r.code, 2);
  EXPECT_EQ(Lines(r.err), 1);
  EXPECT_NE(r.err.find("/nonexistent/session.jsonl"), std::string::npos) << r.err;
}

TEST(Cli, MalformedReplayNamesTheLineAndRunsNothing) {
  std::string f = Write("bad.jsonl", "{\"utterance\": \"recommend a speed\"}\n{not json\n");
  ProcessResult r = Scadas("replay " + f + " --json");
  EXPECT_EQ(r.code, 2);
  EXPECT_TRUE(r.out.empty()) << r.out;
  EXPECT_NE(r.err.find("bad.jsonl:2"), std::string::npos) << r.err;
  std::string g =
      Write("badscene.jsonl", "{\"utterance\": \"hi\", \"scene\": {\"weather\": \"sleet\"}}\n");
  ProcessResult s = Scadas("replay " + g);
  EXPECT_EQ(s.code, 2);
  EXPECT_NE(s.err.find("sleet"), std::string::npos) << s.err;
}

TEST(Cli, MissingFrameFileIsNamedBeforeAnyTurnRuns) {
  std::string f =
      Write("frame.jsonl", "{\"utterance\": \"what do you see\", \"frame\": \"/nope/f.jpg\"}\n");
  ProcessResult r = Scadas("replay " + f);
  EXPECT_EQ(r.code, 2);
  EXPECT_TRUE(r.out.empty());
  EXPECT_NE(r.err.find("/nope/f.jpg"), std::string::npos) << r.err;
}

TEST(Cli, HelpWorksEverywhere) {
  for (const char* sub : {"", "replay", "chat"}) {
    ProcessResult r = Scadas(std::string(sub) + " --help");
    EXPECT_EQ(r.code, 0) << sub;
    EXPECT_NE(r.out.find("Usage"), std::string::npos) << sub;
  }
}

TEST(Cli, UnknownSubcommandIsOneLineAndExitTwo) {
  ProcessResult r = Scadas("fly --to mars");
  EXPECT_EQ(r.code, 2);
  EXPECT_EQ(Lines(r.err), 1) << r.err;
  EXPECT_NE(r.err.find("fly"), std::string::npos) << r.err;
}

TEST(Cli, NoSubcommandIsAnError) {
  ProcessResult r = Scadas("");
  EXPECT_EQ(r.code, 2);
  EXPECT_EQ(Lines(r.err), 1) << r.err;
}

TEST(Cli, ChatHoldsATypedMultiTurnConversation) {
  ProcessResult r =
      Scadas("chat --no-sim --scenario highway --weather fog --visibility 60 --json",
             "how fast should i go in this weather\nmake it 35 instead\nwhat is my set speed\n"
             "turn off lane assist\nyes\nis lane keeping on\n");
  ASSERT_EQ(r.code, 0) << r.err;
  auto lines = r.JsonLines();
  ASSERT_EQ(lines.size(), 6u);
  EXPECT_EQ(lines[0]["proposal"]["arguments"]["speed"], 25);  // fog 60 m on a wet road
  EXPECT_EQ(lines[1]["command"]["arguments"]["speed"], 35);
  EXPECT_NE(lines[2]["response"].get<std::string>().find("35 MPH"), std::string::npos);
  EXPECT_EQ(lines[4]["command"]["name"], "set_lane_keeping");
  EXPECT_NE(lines[5]["response"].get<std::string>().find("off"), std::string::npos);
}

TEST(Cli, ChatWithoutNoSimSaysTheSimulatorIsMissing) {
  ProcessResult r = Scadas("chat", "hello\n");
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find("--no-sim"), std::string::npos);
}

}  // namespace
