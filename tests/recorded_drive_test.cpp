// A recorded drive replayed (issue 25 part 4): a folder of frames and a video
// file, built here from rendered fog frames whose visibility rises, with
// turns placed in them. The belief rests on the recording's frames, and
// `vision describe` / `vision eval` read the recording one frame a line.
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/videoio.hpp>
#include <sstream>

#include "scadas/core/replay.hpp"
#include "scadas/sim/camera_renderer.hpp"
#include "scadas/vision/drive_recording.hpp"

namespace scadas {
namespace {

namespace fs = std::filesystem;

// Fog lifting: visibility from 45 m to 220 m over the frames.
double VisibilityAt(int i, int n) {
  return 45 * std::pow(220.0 / 45, static_cast<double>(i) / (n - 1));
}

std::string FogFrame(double visibility_m, int seed) {
  CameraView v;
  v.road_type = RoadType::kHighway;
  v.weather = Weather::kFog;
  v.fog_beta = 3.912 / visibility_m;
  v.seed = static_cast<std::uint32_t>(seed);
  Result<RenderedFrame> f = RenderCameraFrame(v);
  EXPECT_TRUE(f.ok());
  return f.ok() ? f->jpeg : "";
}

struct CliResult {
  int code;
  std::string out;
};

CliResult Scadas(const std::string& args) {
  const fs::path out = fs::temp_directory_path() / ("scadas_drive_" + std::to_string(getpid()));
  const std::string cmd = std::string(SCADAS_BINARY) + " " + args + " > " + out.string() + " 2>&1";
  const int status = std::system(cmd.c_str());
  std::ifstream in(out);
  std::stringstream ss;
  ss << in.rdbuf();
  fs::remove(out);
  return {WEXITSTATUS(status), ss.str()};
}

std::vector<nlohmann::json> JsonLines(const std::string& text) {
  std::vector<nlohmann::json> out;
  std::istringstream in(text);
  for (std::string l; std::getline(in, l);) {
    if (!l.empty() && l[0] == '{') out.push_back(nlohmann::json::parse(l));
  }
  return out;
}

class RecordedDrive : public ::testing::Test {
 protected:
  static constexpr int kFrames = 24;  // 12 s at 2 Hz
  void SetUp() override {
    dir_ = fs::temp_directory_path() / ("scadas_recorded_drive_" + std::to_string(getpid()));
    fs::remove_all(dir_);
    fs::create_directories(dir_ / "drive");
    std::ofstream index(dir_ / "drive" / "index.csv");
    index << "time_s,file\n";
    for (int i = 0; i < kFrames; ++i) {
      jpegs_.push_back(FogFrame(VisibilityAt(i, kFrames), i + 1));
      const std::string name = "f" + std::to_string(100 + i) + ".jpg";
      std::ofstream(dir_ / "drive" / name, std::ios::binary) << jpegs_.back();
      index << i * 0.5 << "," << name << "\n";
    }
  }
  void TearDown() override { fs::remove_all(dir_); }

  // The same frames as a video at 4 fps (each frame twice): read at 2 Hz.
  bool WriteVideo(const fs::path& path, const char fourcc[4]) {
    cv::VideoWriter w(path.string(),
                      cv::VideoWriter::fourcc(fourcc[0], fourcc[1], fourcc[2], fourcc[3]), 4,
                      cv::Size(640, 360));
    if (!w.isOpened()) return false;
    for (const std::string& j : jpegs_) {
      cv::Mat img = cv::imdecode(std::vector<uchar>(j.begin(), j.end()), cv::IMREAD_COLOR);
      w.write(img);
      w.write(img);
    }
    w.release();
    return fs::exists(path) && fs::file_size(path) > 0;
  }

  // Three recommendations in the recording: at 3 s, 5 s and near the end.
  fs::path Replay(const std::string& recording) {
    const fs::path p = dir_ / "replay.jsonl";
    const std::string ask = "{\"utterance\": \"Could you recommend a safe speed for this road?\"";
    std::ofstream(p) << ask
                     << ", \"telemetry\": {\"speed_mph\": 60, \"speed_limit_mph\": 65, "
                        "\"road_type\": \"highway\", \"edge\": \"hw_north\"}, \"recording\": "
                     << recording << ", \"at_s\": 3}\n"
                     << ask << ", \"at_s\": 5}\n"
                     << ask << ", \"at_s\": 11.5}\n";
    return p;
  }

  // The turns rest on the recording's frames, and the belief follows the fog lifting.
  void ExpectBeliefFollowsTheRecording(const CliResult& r, std::vector<nlohmann::json>* traces) {
    ASSERT_EQ(r.code, 0) << r.out;
    std::vector<nlohmann::json>& t = *traces;
    t = JsonLines(r.out);
    ASSERT_EQ(t.size(), 3u) << r.out;
    std::vector<nlohmann::json> b;
    for (const nlohmann::json& turn : t) {
      EXPECT_EQ(turn["context"]["scene_source"], "vision") << turn.dump();
      b.push_back(turn["context"]["belief"]);
      EXPECT_GT(b.back()["frames"].get<int>(), 1) << b.back().dump();
      EXPECT_GT(b.back()["span_s"].get<double>(), 1.0) << b.back().dump();
      ASSERT_TRUE(b.back()["visibility_m"].is_object()) << b.back().dump();
    }
    // Between the first two turns the view barely changes: the belief keeps
    // the first turn's frames and adds those that arrived since.
    EXPECT_GT(b[1]["frames"].get<int>(), b[0]["frames"].get<int>()) << b[1].dump();
    EXPECT_GT(b[1]["span_s"].get<double>(), b[0]["span_s"].get<double>()) << b[1].dump();
    EXPECT_DOUBLE_EQ(t[0]["context"]["telemetry"]["time_s"].get<double>(), 3);
    EXPECT_DOUBLE_EQ(t[2]["context"]["telemetry"]["time_s"].get<double>(), 11.5);
    // Thinner fog at the end: the belief's visibility rises.
    EXPECT_GT(b[2]["visibility_m"]["mid_m"].get<double>(),
              b[0]["visibility_m"]["mid_m"].get<double>() * 1.3)
        << b[0].dump() << "\n"
        << b[2].dump();
    bool noted = false;
    for (const auto& n : t[0]["notes"]) noted |= n.get<std::string>().find("recording") == 0;
    EXPECT_TRUE(noted) << t[0]["notes"].dump();
  }

  fs::path dir_;
  std::vector<std::string> jpegs_;
};

TEST_F(RecordedDrive, ReplayFromAFolderOfFramesFeedsTheBelief) {
  // With a telemetry track: the car speeds up at 8 s on a faster road.
  std::ofstream(dir_ / "track.jsonl")
      << "{\"time_s\": 0, \"speed_mph\": 40}\n"
         "# the road opens up\n"
         "{\"time_s\": 8, \"speed_mph\": 52, \"speed_limit_mph\": 70}\n";
  std::vector<nlohmann::json> t;
  ExpectBeliefFollowsTheRecording(
      Scadas("replay --json --no-memory " +
             Replay("{\"path\": \"" + (dir_ / "drive").string() + "\", \"telemetry\": \"" +
                    (dir_ / "track.jsonl").string() + "\"}")
                 .string()),
      &t);
  ASSERT_EQ(t.size(), 3u);
  // The line's own telemetry wins at its turn; the track's record at 8 s holds at 11.5 s.
  EXPECT_DOUBLE_EQ(t[0]["context"]["telemetry"]["speed_mph"].get<double>(), 60);
  EXPECT_DOUBLE_EQ(t[2]["context"]["telemetry"]["speed_mph"].get<double>(), 52);
  EXPECT_DOUBLE_EQ(t[2]["context"]["telemetry"]["speed_limit_mph"].get<double>(), 70);

  std::ofstream(dir_ / "bad_track.jsonl") << "{\"time_s\": 0, \"speed_mph\": -3}\n";
  CliResult bad =
      Scadas("replay --json --no-memory " +
             Replay("{\"path\": \"" + (dir_ / "drive").string() + "\", \"telemetry\": \"" +
                    (dir_ / "bad_track.jsonl").string() + "\"}")
                 .string());
  EXPECT_EQ(bad.code, 2);
  EXPECT_NE(bad.out.find("bad_track.jsonl:1:"), std::string::npos) << bad.out;
}

TEST_F(RecordedDrive, ReplayFromAVideoFeedsTheBelief) {
  ASSERT_TRUE(WriteVideo(dir_ / "drive.avi", "MJPG")) << "OpenCV cannot write MJPG .avi here";
  std::vector<nlohmann::json> t;
  ExpectBeliefFollowsTheRecording(
      Scadas("replay --json --no-memory " +
             Replay("{\"path\": \"" + (dir_ / "drive.avi").string() + "\", \"sample_hz\": 2}")
                 .string()),
      &t);
}

TEST_F(RecordedDrive, Mp4IsReadWhenThisOpenCVCanWriteOne) {
  if (!WriteVideo(dir_ / "drive.mp4", "mp4v")) GTEST_SKIP() << "no mp4v writer in this OpenCV";
  Result<std::unique_ptr<DriveRecording>> rec = DriveRecording::Open((dir_ / "drive.mp4").string());
  ASSERT_TRUE(rec.ok()) << rec.status().ToString();
  int frames = 0;
  double last = -1;
  while (true) {
    Result<std::optional<RecordedFrame>> f = (*rec)->Next();
    ASSERT_TRUE(f.ok()) << f.status().ToString();
    if (!*f) break;
    EXPECT_GT((*f)->time_s, last);
    last = (*f)->time_s;
    ++frames;
  }
  EXPECT_EQ(frames, kFrames);  // 48 video frames at 4 fps, read at 2 Hz
  EXPECT_NEAR(last, (kFrames - 1) * 0.5, 1e-6);
}

TEST_F(RecordedDrive, DescribeAndEvalGiveOneLineAFrameWithItsTime) {
  ASSERT_TRUE(WriteVideo(dir_ / "drive.avi", "MJPG"));
  CliResult d = Scadas("vision describe --json --no-pedestrians " + (dir_ / "drive.avi").string());
  ASSERT_EQ(d.code, 0) << d.out;
  std::vector<nlohmann::json> lines = JsonLines(d.out);
  ASSERT_EQ(lines.size(), static_cast<size_t>(kFrames)) << d.out;
  EXPECT_DOUBLE_EQ(lines[3]["time_s"].get<double>(), 1.5);
  EXPECT_EQ(lines[0]["facts"]["weather"], "fog") << lines[0].dump();

  const fs::path csv = dir_ / "per_image.csv";
  CliResult e = Scadas("vision eval --json --recording " + (dir_ / "drive").string() +
                       " --truth fog --per-image " + csv.string());
  ASSERT_EQ(e.code, 0) << e.out;
  nlohmann::json j = nlohmann::json::parse(e.out);
  ASSERT_EQ(j["images"].size(), static_cast<size_t>(kFrames));
  EXPECT_DOUBLE_EQ(j["images"][2]["time_s"].get<double>(), 1.0);
  EXPECT_EQ(j["images"][2]["truth"], "fog");
  EXPECT_EQ(j["plan"]["wet_frames"], kFrames);
  std::ifstream in(csv);
  int rows = 0;
  for (std::string l; std::getline(in, l);) ++rows;
  EXPECT_EQ(rows, kFrames + 1);  // the header, then a row a frame
}

TEST(RecordedDriveFormat, ReplayLinesPlaceTurnsAndOldFilesStayValid) {
  Result<std::vector<ReplayTurn>> t = ParseReplay(
      "{\"utterance\": \"a\", \"frame\": \"x.jpg\"}\n"
      "{\"utterance\": \"b\", \"recording\": {\"path\": \"d.avi\", \"telemetry\": \"t.jsonl\"}, "
      "\"at_s\": 3}\n"
      "{\"utterance\": \"c\"}\n"
      "{\"utterance\": \"d\", \"frame\": \"y.jpg\"}\n",
      "r.jsonl", "");
  ASSERT_TRUE(t.ok()) << t.status().ToString();
  EXPECT_FALSE((*t)[0].recording);
  ASSERT_TRUE((*t)[1].recording);
  EXPECT_FALSE((*t)[1].frame_path);  // the recording is the view now
  EXPECT_EQ((*t)[1].recording->telemetry_path, "t.jsonl");
  EXPECT_DOUBLE_EQ(*(*t)[1].at_s, 3);
  EXPECT_DOUBLE_EQ(*(*t)[2].at_s, 3 + kTurnSpacingS);  // carried, a turn's pace later
  EXPECT_FALSE((*t)[3].recording);                     // a frame ends it
  for (const char* bad : {"{\"utterance\": \"a\", \"at_s\": 3}",
                          "{\"utterance\": \"a\", \"recording\": \"d\", \"frame\": \"x.jpg\"}",
                          "{\"utterance\": \"a\", \"recording\": {\"path\": \"d\", \"fps\": 0}}",
                          "{\"utterance\": \"a\", \"recording\": \"d\", \"at_s\": 4}\n"
                          "{\"utterance\": \"b\", \"at_s\": 2}"}) {
    EXPECT_FALSE(ParseReplay(bad, "r.jsonl", "").ok()) << bad;
  }
}

TEST_F(RecordedDrive, AMissingRecordingIsNamedAndRunsNothing) {
  CliResult r = Scadas("replay --json --no-memory " +
                       Replay("\"" + (dir_ / "nothing.avi").string() + "\"").string());
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.out.find("replay.jsonl:1: recording:"), std::string::npos) << r.out;
  EXPECT_EQ(r.out.find("\"turn\""), std::string::npos) << r.out;
}

}  // namespace
}  // namespace scadas
