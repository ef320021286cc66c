// Reading labelled frames for the vision eval (scadas/vision_eval.hpp): the
// rendered frames' JSON truth, the photos' labels CSV, and its split file.
#include <algorithm>
#include <cctype>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <set>

#include "scadas/core/file_bytes.hpp"
#include "scadas/vision/vision_eval.hpp"

namespace scadas {
namespace {

namespace fs = std::filesystem;

std::string Lower(std::string s) {
  std::transform(s.begin(), s.end(), s.begin(),
                 [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  return s;
}

// One CSV record (RFC 4180 quoting; no newlines inside fields).
std::vector<std::string> SplitCsv(const std::string& line) {
  std::vector<std::string> out(1);
  bool quoted = false;
  for (size_t i = 0; i < line.size(); ++i) {
    char c = line[i];
    if (quoted) {
      if (c == '"' && i + 1 < line.size() && line[i + 1] == '"') {
        out.back() += '"';
        ++i;
      } else if (c == '"') {
        quoted = false;
      } else {
        out.back() += c;
      }
    } else if (c == '"') {
      quoted = true;
    } else if (c == ',') {
      out.emplace_back();
    } else if (c != '\r') {
      out.back() += c;
    }
  }
  return out;
}

// A note doubts the weather label when it says the frame looks like
// something else (rain, spray, snow) or is too dark to tell. A rain photo's
// note that says "heavy rain" or "spray" confirms its label.
bool NoteDoubtsWeather(const std::string& note, Weather label) {
  const std::string n = Lower(note);
  for (const char* w : {"rain", "spray", "snow", "dark", "dusk", "night"}) {
    const bool rainy = std::string_view(w) == "rain" || std::string_view(w) == "spray";
    if (rainy && label == Weather::kRain) continue;
    if (n.find(w) != std::string::npos) return true;
  }
  return false;
}

}  // namespace

std::string SourceName(const std::string& dir) {
  std::error_code ec;
  fs::path p = fs::absolute(dir, ec).lexically_normal();
  if (p.filename().empty()) p = p.parent_path();  // "dir/" names dir
  return p.filename().string();
}

Result<std::vector<LabelledFrame>> ReadRenderedFrames(const std::string& dir) {
  std::error_code ec;
  if (!fs::is_directory(dir, ec)) return Status::NotFound(dir + ": no such directory");
  std::vector<fs::path> jsons;
  for (const auto& e : fs::directory_iterator(dir, ec)) {
    if (e.path().extension() == ".json") jsons.push_back(e.path());
  }
  std::sort(jsons.begin(), jsons.end());
  std::vector<LabelledFrame> out;
  for (const fs::path& j : jsons) {
    fs::path jpg = j;
    jpg.replace_extension(".jpg");
    if (!fs::exists(jpg, ec)) continue;
    Result<std::string> text = ReadFileBytes(j.string());
    if (!text.ok()) return text.status();
    nlohmann::json truth = nlohmann::json::parse(*text, nullptr, false);
    if (truth.is_discarded() || !truth.contains("facts")) {
      return Status::InvalidArgument(j.string() + ": not a ground-truth file");
    }
    SceneFacts f;
    if (Status s = SceneFactsFromJson(truth["facts"], &f); !s.ok()) {
      return Status::InvalidArgument(j.string() + ": " + s.message());
    }
    LabelledFrame lf;
    lf.file = jpg.string();
    lf.weather = f.weather;
    lf.road_type = f.road_type;
    lf.light = f.light;
    lf.traffic = f.traffic;
    if (truth.contains("visibility_m") && truth["visibility_m"].is_number()) {
      lf.visibility_m = truth["visibility_m"].get<double>();
    } else if (f.visibility_m) {
      lf.visibility_m = f.visibility_m;
    }
    lf.lanes = f.lanes;
    lf.vehicles_ahead = f.vehicles_ahead;
    lf.label = std::string(ToString(f.weather));
    lf.source = SourceName(dir);
    lf.group = std::string(ToString(f.road_type)) + "-" + std::string(ToString(f.weather));
    if (f.light == Light::kNight) lf.group += "-night";
    out.push_back(std::move(lf));
  }
  if (out.empty()) return Status::NotFound(dir + ": no NNNN.jpg + NNNN.json frames");
  return out;
}

Result<std::vector<LabelledFrame>> ReadLabelsCsv(const std::string& csv_path) {
  std::ifstream in(csv_path);
  if (!in) return Status::NotFound(csv_path + ": cannot open");
  std::string line;
  if (!std::getline(in, line)) return Status::InvalidArgument(csv_path + ": empty");
  std::vector<std::string> header = SplitCsv(line);
  auto col = [&header](const char* name) -> int {
    for (size_t i = 0; i < header.size(); ++i) {
      if (header[i] == name) return static_cast<int>(i);
    }
    return -1;
  };
  const int c_file = col("file"), c_weather = col("weather"), c_road = col("road_type"),
            c_note = col("note");
  if (c_file < 0 || c_weather < 0) {
    return Status::InvalidArgument(csv_path + ": needs the columns file and weather");
  }
  const fs::path base = fs::path(csv_path).parent_path();
  // The source is the CSV's folder ("images", "images-mwd").
  const std::string source = SourceName(base.empty() ? "." : base.string());
  std::vector<LabelledFrame> out;
  int line_no = 1;
  while (std::getline(in, line)) {
    ++line_no;
    if (line.find_first_not_of(" \t\r") == std::string::npos) continue;
    std::vector<std::string> f = SplitCsv(line);
    auto get = [&f](int c) { return c >= 0 && c < static_cast<int>(f.size()) ? f[c] : ""; };
    LabelledFrame lf;
    lf.file = (base / get(c_file)).string();
    lf.source = source;
    if (get(c_file).empty()) {
      return Status::InvalidArgument(csv_path + ":" + std::to_string(line_no) + ": no file");
    }
    // A weather the analyser does not know (snow, night, ...) is kept, unscored.
    Weather w = Weather::kUnknown;
    lf.label = get(c_weather);
    if (ParseWeather(Lower(lf.label), &w) && w != Weather::kUnknown) {
      lf.weather = w;
      lf.group = std::string(ToString(w));
    } else {
      lf.group = "unscored";
    }
    const std::string road = Lower(get(c_road));
    if (road.rfind("urban", 0) == 0) {
      lf.road_type = RoadType::kUrban;
    } else if (road.rfind("highway", 0) == 0) {
      lf.road_type = RoadType::kHighway;
    }
    lf.note = get(c_note);
    lf.flagged = NoteDoubtsWeather(lf.note, w);
    out.push_back(std::move(lf));
  }
  return out;
}

Result<std::vector<LabelledFrame>> SelectSplitPart(const std::vector<LabelledFrame>& frames,
                                                   const std::string& split_csv,
                                                   const std::string& part) {
  std::ifstream in(split_csv);
  if (!in) return Status::NotFound(split_csv + ": cannot open");
  std::string line;
  std::getline(in, line);
  const std::vector<std::string> header = SplitCsv(line);
  if (header.size() < 2 || header[0] != "file" || header[1] != "part") {
    return Status::InvalidArgument(split_csv + ": needs the header file,part");
  }
  std::set<std::string> wanted;
  std::set<std::string> parts;
  while (std::getline(in, line)) {
    std::vector<std::string> f = SplitCsv(line);
    if (f.size() < 2) continue;
    parts.insert(f[1]);
    if (f[1] == part) wanted.insert(fs::path(f[0]).lexically_normal().string());
  }
  if (!parts.count(part)) {
    return Status::InvalidArgument(split_csv + ": no part '" + part + "'");
  }
  std::vector<LabelledFrame> out;
  for (const LabelledFrame& lf : frames) {
    const std::string file = fs::path(lf.file).lexically_normal().string();
    for (const std::string& w : wanted) {
      if (file.size() >= w.size() + 1 && file.compare(file.size() - w.size(), w.size(), w) == 0 &&
          file[file.size() - w.size() - 1] == '/') {
        out.push_back(lf);
        break;
      }
    }
  }
  return out;
}

}  // namespace scadas
