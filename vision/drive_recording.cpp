// Reading a recorded drive (scadas/vision/drive_recording.hpp).
#include "scadas/vision/drive_recording.hpp"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <iomanip>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/videoio.hpp>
#include <sstream>
#include <vector>

#include "scadas/core/file_bytes.hpp"

namespace scadas {
namespace {

namespace fs = std::filesystem;

std::string LowerExt(const std::string& path) {
  std::string ext = fs::path(path).extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(),
                 [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  return ext;
}

bool LooksLikeImage(const std::string& path) {
  const std::string ext = LowerExt(path);
  return ext == ".jpg" || ext == ".jpeg" || ext == ".png" || ext == ".bmp";
}

std::vector<std::string> SplitComma(const std::string& line) {
  std::vector<std::string> out(1);
  for (char c : line) {
    if (c == ',') {
      out.emplace_back();
    } else if (c != '\r') {
      out.back() += c;
    }
  }
  for (std::string& f : out) {
    const size_t a = f.find_first_not_of(" \t\"");
    const size_t b = f.find_last_not_of(" \t\"");
    f = a == std::string::npos ? "" : f.substr(a, b - a + 1);
  }
  return out;
}

struct FolderEntry {
  double time_s;
  fs::path file;
  std::string label;
};

class FolderRecording final : public DriveRecording {
 public:
  FolderRecording(std::string path, std::vector<FolderEntry> entries)
      : DriveRecording(std::move(path)), entries_(std::move(entries)) {}

  Result<std::optional<RecordedFrame>> Next() override {
    if (next_ >= entries_.size()) return std::optional<RecordedFrame>();
    const FolderEntry& e = entries_[next_++];
    Result<std::string> bytes = ReadFileBytes(e.file.string());
    if (!bytes.ok()) return Status::IOError(e.file.string() + ": " + bytes.status().message());
    RecordedFrame f;
    f.time_s = e.time_s;
    f.name = e.file.string();
    f.jpeg = std::move(*bytes);
    f.truth_label = e.label;
    std::string lower = e.label;
    std::transform(lower.begin(), lower.end(), lower.begin(),
                   [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
    if (Weather w; !lower.empty() && ParseWeather(lower, &w) && w != Weather::kUnknown) f.truth = w;
    return std::optional<RecordedFrame>(std::move(f));
  }

 private:
  std::vector<FolderEntry> entries_;
  size_t next_ = 0;
};

// index.csv: time_s,file[,weather]; the times never go back.
Result<std::vector<FolderEntry>> ReadIndex(const fs::path& dir, const fs::path& index) {
  std::ifstream in(index);
  std::string line;
  if (!std::getline(in, line)) return Status::InvalidArgument(index.string() + ": empty");
  const std::vector<std::string> header = SplitComma(line);
  int c_time = -1, c_file = -1, c_weather = -1;
  for (size_t i = 0; i < header.size(); ++i) {
    if (header[i] == "time_s") c_time = static_cast<int>(i);
    if (header[i] == "file") c_file = static_cast<int>(i);
    if (header[i] == "weather") c_weather = static_cast<int>(i);
  }
  if (c_time < 0 || c_file < 0) {
    return Status::InvalidArgument(index.string() + ": needs the header time_s,file");
  }
  std::vector<FolderEntry> out;
  int n = 1;
  while (std::getline(in, line)) {
    ++n;
    if (line.find_first_not_of(" \t\r") == std::string::npos) continue;
    const std::vector<std::string> f = SplitComma(line);
    auto get = [&f](int c) { return c >= 0 && c < static_cast<int>(f.size()) ? f[c] : ""; };
    const std::string where = index.string() + ":" + std::to_string(n) + ": ";
    double t = 0;
    try {
      size_t used = 0;
      t = std::stod(get(c_time), &used);
      if (used != get(c_time).size() || !std::isfinite(t) || t < 0) throw std::invalid_argument("");
    } catch (const std::exception&) {
      return Status::InvalidArgument(where + "time_s '" + get(c_time) +
                                     "' is not a time in seconds");
    }
    if (!out.empty() && t < out.back().time_s) {
      return Status::InvalidArgument(where + "time_s goes back in time");
    }
    if (get(c_file).empty()) return Status::InvalidArgument(where + "no file");
    out.push_back({t, dir / get(c_file), get(c_weather)});
  }
  if (out.empty()) return Status::InvalidArgument(index.string() + ": no frames");
  return out;
}

Result<std::unique_ptr<DriveRecording>> OpenFolder(const std::string& path,
                                                   const DriveRecordingOptions& o) {
  const fs::path dir(path);
  std::error_code ec;
  std::vector<FolderEntry> entries;
  if (fs::exists(dir / "index.csv", ec)) {
    Result<std::vector<FolderEntry>> r = ReadIndex(dir, dir / "index.csv");
    if (!r.ok()) return r.status();
    entries = std::move(*r);
  } else {
    std::vector<fs::path> files;
    for (const auto& e : fs::directory_iterator(dir, ec)) {
      if (e.is_regular_file() && LooksLikeImage(e.path().string())) files.push_back(e.path());
    }
    std::sort(files.begin(), files.end());
    for (size_t i = 0; i < files.size(); ++i) {
      entries.push_back({static_cast<double>(i) / o.fps, files[i], ""});
    }
  }
  if (entries.empty()) {
    return Status::InvalidArgument(path + ": no frames (.jpg/.png images or index.csv)");
  }
  return std::unique_ptr<DriveRecording>(new FolderRecording(path, std::move(entries)));
}

std::string VideoFrameName(const std::string& path, double t) {
  std::ostringstream o;
  o << path << "@" << std::fixed << std::setprecision(2) << t << "s";
  return o.str();
}

class VideoRecording final : public DriveRecording {
 public:
  VideoRecording(std::string path, std::unique_ptr<cv::VideoCapture> cap, double fps,
                 double sample_hz)
      : DriveRecording(std::move(path)), cap_(std::move(cap)), fps_(fps), every_s_(1 / sample_hz) {}

  Result<std::optional<RecordedFrame>> Next() override {
    cv::Mat frame;
    while (cap_->read(frame)) {
      // The video's own clock: the frame's index over its frame rate (a
      // container's timestamps are not always there).
      const double t = static_cast<double>(index_++) / fps_;
      if (t + 1e-6 < next_s_ || frame.empty()) continue;
      next_s_ = std::floor(t / every_s_ + 1e-6) * every_s_ + every_s_;
      std::vector<unsigned char> jpeg;
      try {
        if (!cv::imencode(".jpg", frame, jpeg, {cv::IMWRITE_JPEG_QUALITY, 90})) {
          return Status::Internal(path() + ": cannot encode the frame at " + std::to_string(t) +
                                  " s");
        }
      } catch (const cv::Exception& e) {
        return Status::Internal(path() + ": " + e.what());
      }
      RecordedFrame f;
      f.time_s = t;
      f.name = VideoFrameName(path(), t);
      f.jpeg.assign(jpeg.begin(), jpeg.end());
      return std::optional<RecordedFrame>(std::move(f));
    }
    return std::optional<RecordedFrame>();
  }

 private:
  std::unique_ptr<cv::VideoCapture> cap_;
  double fps_, every_s_;
  long index_ = 0;
  double next_s_ = 0;
};

Result<std::unique_ptr<DriveRecording>> OpenVideo(const std::string& path,
                                                  const DriveRecordingOptions& o) {
  auto cap = std::make_unique<cv::VideoCapture>();
  try {
    if (!cap->open(path, cv::CAP_ANY) || !cap->isOpened()) {
      return Status::InvalidArgument(path + ": OpenCV cannot open this video");
    }
  } catch (const cv::Exception& e) {
    return Status::InvalidArgument(path + ": OpenCV cannot open this video: " + e.what());
  }
  double fps = cap->get(cv::CAP_PROP_FPS);
  if (!std::isfinite(fps) || fps <= 0 || fps > 1000) {
    return Status::InvalidArgument(path + ": the video gives no frame rate");
  }
  return std::unique_ptr<DriveRecording>(
      new VideoRecording(path, std::move(cap), fps, o.sample_hz));
}

}  // namespace

bool LooksLikeVideo(const std::string& path) {
  const std::string ext = LowerExt(path);
  for (const char* v : {".avi", ".mp4", ".mkv", ".mov", ".webm", ".m4v", ".mpg", ".mpeg", ".wmv"}) {
    if (ext == v) return true;
  }
  return false;
}

bool LooksLikeRecording(const std::string& path) {
  std::error_code ec;
  return fs::is_directory(path, ec) || LooksLikeVideo(path);
}

Result<std::unique_ptr<DriveRecording>> DriveRecording::Open(const std::string& path,
                                                             const DriveRecordingOptions& options) {
  if (!(options.fps > 0 && options.fps <= 1000)) {
    return Status::InvalidArgument("fps must be above 0 (frames a second), got " +
                                   std::to_string(options.fps));
  }
  if (!(options.sample_hz > 0 && options.sample_hz <= 1000)) {
    return Status::InvalidArgument("sample_hz must be above 0 (frames a second), got " +
                                   std::to_string(options.sample_hz));
  }
  std::error_code ec;
  if (!fs::exists(path, ec)) return Status::NotFound(path + ": no such file or folder");
  if (fs::is_directory(path, ec)) return OpenFolder(path, options);
  if (!LooksLikeVideo(path)) {
    return Status::InvalidArgument(path + ": not a video (.avi, .mp4, ...) or a folder of frames");
  }
  return OpenVideo(path, options);
}

}  // namespace scadas
