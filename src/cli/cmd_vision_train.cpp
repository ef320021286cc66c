// scadas vision train: renders its own frames (fixed index ranges, so the
// model is reproducible), reads the "tune" part of the real photos' split,
// and fits the weather model. The ranges are apart from those the tests and
// the eval report score (0-59 and 1000-1059).
#include "cmd_vision_train.hpp"

#include <filesystem>
#include <fstream>
#include <iostream>
#include <nlohmann/json.hpp>
#include <optional>

#include "scadas/core/file_bytes.hpp"
#include "scadas/core/road_conditions.hpp"
#include "scadas/sim/camera_renderer.hpp"
#include "scadas/vision/vision_eval.hpp"
#include "scadas/vision/weather_model.hpp"
#include "scadas/vision/weather_train.hpp"

namespace scadas::cli {
namespace {

constexpr int kTrainDay = 2000, kTrainNight = 2500, kCalDay = 3000, kCalNight = 3500;

// Rendered frames of both scenarios and every weather of the table,
// indexes [start, start + n).
std::vector<LabelledFrame> RenderRange(int start, int n, bool night) {
  std::vector<LabelledFrame> out;
  for (const char* scenario : {"highway", "downtown"}) {
    for (const WeatherRow& row : WeatherTable()) {
      const Weather w = row.weather;
      for (int i = start; i < start + n; ++i) {
        Result<SyntheticFrame> sf = SyntheticScenarioFrame(scenario, w, night, i);
        if (!sf.ok()) continue;
        Result<RenderedFrame> f = RenderCameraFrame(sf->view);
        if (!f.ok()) continue;
        LabelledFrame lf;
        lf.file = std::string(scenario) + "-" + std::string(ToString(w)) + "-" + std::to_string(i);
        lf.bytes = f->jpeg;
        lf.weather = w;
        out.push_back(std::move(lf));
      }
    }
  }
  return out;
}

void Append(std::vector<vision::WeatherSample>* to, std::vector<vision::WeatherSample> from) {
  to->insert(to->end(), std::make_move_iterator(from.begin()), std::make_move_iterator(from.end()));
}

// Accuracy and mean log loss of `m` on `set`, for the summary.
nlohmann::json Score(const vision::WeatherModel& m, const std::vector<vision::WeatherSample>& set) {
  int hit = 0;
  double loss = 0;
  for (const vision::WeatherSample& s : set) {
    auto p = vision::RawProbabilities(m, s.x, m.temperature);
    int top = static_cast<int>(std::max_element(p.begin(), p.end()) - p.begin());
    hit += top == s.label;
    loss -= std::log(std::max(1e-12, p[s.label]));
  }
  const double n = std::max<size_t>(1, set.size());
  return {{"samples", set.size()}, {"accuracy", hit / n}, {"log_loss", loss / n}};
}

}  // namespace

CLI::App* AddVisionTrain(CLI::App* vision, const std::shared_ptr<TrainCli>& o) {
  CLI::App* train = vision->add_subcommand(
      "train",
      "Fit the weather model on rendered frames (fixed index ranges) and the 'tune' part of the "
      "real photos, write it as JSON (rebuild to compile it in)");
  train->add_option("--labels", o->labels, "Real photos' labels CSV (one or more)")
      ->required()
      ->check(CLI::ExistingFile);
  train->add_option("--split", o->split, "Split CSV (file,part); its 'tune' part is trained on")
      ->required()
      ->check(CLI::ExistingFile);
  train->add_option("--out", o->out, "Model file to write (data/vision/weather_model.json)")
      ->required();
  train
      ->add_option("--real-weight", o->real_weight,
                   "How many rendered frames one real photo (and each jittered copy) counts for")
      ->check(CLI::Range(0.1, 20.0))
      ->capture_default_str();
  train->add_option("--per-cell", o->per_cell, "Rendered day frames per scenario and weather")
      ->check(CLI::Range(4, 400))
      ->capture_default_str();
  train
      ->add_option("--rendered-jitter", o->rendered_jitter,
                   "Jittered copies of each rendered training frame (other cameras' look)")
      ->check(CLI::Range(0, 8))
      ->capture_default_str();
  train
      ->add_option("--keep", o->keep,
                   "A model whose weathers stay exactly as they are: only the table's weathers "
                   "it lacks are fitted (how a new weather is added)")
      ->check(CLI::ExistingFile);
  return train;
}

int RunVisionTrain(const GlobalOptions& g, const TrainCli& o) {
  std::vector<LabelledFrame> photos;
  std::string labels_words;
  for (const std::string& csv : o.labels) {
    Result<std::vector<LabelledFrame>> some = ReadLabelsCsv(csv);
    if (!some.ok()) return Fail(some.status().message());
    photos.insert(photos.end(), some->begin(), some->end());
    labels_words += " " + csv;
  }
  Result<std::vector<LabelledFrame>> tune = SelectSplitPart(photos, o.split, "tune");
  if (!tune.ok()) return Fail(tune.status().message());
  int skipped = 0;
  std::vector<vision::WeatherSample> train, cal;
  const int n_night = std::max(1, o.per_cell / 2);
  Append(&train, vision::SamplesFromFrames(RenderRange(kTrainDay, o.per_cell, false),
                                           "rendered:train", o.rendered_jitter, 1, 1, &skipped));
  Append(&train,
         vision::SamplesFromFrames(RenderRange(kTrainNight, n_night, true), "rendered:train-night",
                                   o.rendered_jitter, 1, 2, &skipped));
  Append(&train, vision::SamplesFromFrames(*tune, "real:tune", 4, o.real_weight, 3, &skipped));
  Append(&cal, vision::SamplesFromFrames(RenderRange(kCalDay, o.per_cell / 2, false),
                                         "rendered:calibration", 1, 1, 4, &skipped));
  Append(&cal, vision::SamplesFromFrames(RenderRange(kCalNight, std::max(1, n_night / 2), true),
                                         "rendered:calibration-night", 1, 1, 5, &skipped));
  // Real photos for the temperature: other jittered copies of the tune part
  // (the held-out part stays unseen).
  std::vector<vision::WeatherSample> real_cal =
      vision::SamplesFromFrames(*tune, "real:tune", 4, o.real_weight, 6, &skipped);
  for (vision::WeatherSample& s : real_cal) {
    if (s.source.find("jittered") != std::string::npos) cal.push_back(std::move(s));
  }
  vision::TrainOptions options;
  std::optional<vision::WeatherModel> keep;
  if (!o.keep.empty()) {
    Result<std::string> text = ReadFileBytes(o.keep);
    if (!text.ok()) return Fail(text.status().message());
    const nlohmann::json j = nlohmann::json::parse(*text, nullptr, false);
    if (j.is_discarded()) return Fail(o.keep + ": not JSON");
    Result<vision::WeatherModel> base = vision::WeatherModel::FromJson(j, /*partial=*/true);
    if (!base.ok()) return Fail(o.keep + ": " + base.status().message());
    keep = std::move(*base);
    options.keep = &*keep;
  }
  Result<vision::WeatherModel> m = vision::TrainWeatherModel(train, cal, options);
  if (!m.ok()) return Fail(m.status().message());
  m->provenance["command"] = "scadas vision train --labels" + labels_words + " --split " + o.split +
                             " --out " + o.out + " --per-cell " + std::to_string(o.per_cell) +
                             " --real-weight " + std::to_string(o.real_weight) +
                             " --rendered-jitter " + std::to_string(o.rendered_jitter) +
                             (o.keep.empty() ? "" : " --keep " + o.keep);
  m->provenance["rendered_train"] = {{"day_indexes", {kTrainDay, kTrainDay + o.per_cell - 1}},
                                     {"night_indexes", {kTrainNight, kTrainNight + n_night - 1}},
                                     {"jittered_copies", o.rendered_jitter}};
  m->provenance["rendered_calibration"] = {
      {"day_indexes", {kCalDay, kCalDay + o.per_cell / 2 - 1}},
      {"night_indexes", {kCalNight, kCalNight + std::max(1, n_night / 2) - 1}}};
  m->provenance["real"] = {
      {"split", "tune part of " + std::filesystem::path(o.split).filename().string()},
      {"photos", tune->size()},
      {"jittered_copies", 4},
      {"weight", o.real_weight}};
  m->provenance["train_score"] = Score(*m, train);
  m->provenance["calibration_score"] = Score(*m, cal);
  m->provenance["skipped_frames"] = skipped;
  std::ofstream out(o.out);
  out << m->ToJson().dump(1) << "\n";
  if (!out) return Fail("cannot write " + o.out);
  if (g.json) {
    std::cout << m->provenance.dump() << "\n";
  } else {
    std::cout << "wrote " << o.out << ": " << train.size() << " training and " << cal.size()
              << " calibration samples, temperature " << m->temperature << ", novelty bounds "
              << m->soft_novelty << " / " << m->max_novelty << "\n  train "
              << m->provenance["train_score"].dump() << "\n  calibration "
              << m->provenance["calibration_score"].dump()
              << "\nrebuild (cmake --build) to compile the model in.\n";
  }
  return kExitOk;
}

}  // namespace scadas::cli
