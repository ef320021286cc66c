// scadas vision train: fit the weather model (data/vision/weather_model.json).
#pragma once

#include <CLI/CLI.hpp>
#include <memory>
#include <string>

#include "cli_common.hpp"

namespace scadas::cli {

struct TrainCli {
  std::string labels;  // real photos' LABELS.csv
  std::string split;   // data/vision/real_split.csv: its "tune" part is trained on
  std::string out;
  int per_cell = 40;   // rendered day frames per scenario x weather
};

CLI::App* AddVisionTrain(CLI::App* vision, const std::shared_ptr<TrainCli>& o);
int RunVisionTrain(const GlobalOptions& g, const TrainCli& o);

}  // namespace scadas::cli
