// scadas vision train: fit the weather model (data/vision/weather_model.json).
#pragma once

#include <CLI/CLI.hpp>
#include <memory>
#include <string>
#include <vector>

#include "cli_common.hpp"

namespace scadas::cli {

struct TrainCli {
  std::vector<std::string> labels;  // real photos' LABELS.csv files
  std::string split;                // data/vision/real_split.csv: its "tune" part is trained on
  std::string out;
  int per_cell = 40;        // rendered day frames per scenario x weather
  double real_weight = 3;   // a real photo counts for this many rendered frames
  std::string keep;         // a model whose classes stay as they are ("" : fit them all)
  int rendered_jitter = 1;  // jittered copies of each rendered training frame
};

CLI::App* AddVisionTrain(CLI::App* vision, const std::shared_ptr<TrainCli>& o);
int RunVisionTrain(const GlobalOptions& g, const TrainCli& o);

}  // namespace scadas::cli
