// The embedding's parts, private to memory/: the image descriptor is stored
// on its own so a new embedding version can be computed without the frame.
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "scadas/scene.hpp"

namespace scadas::memory {

// Colour thumbnail + colour histogram + edge orientation histogram of an
// encoded image; nullopt when it does not decode.
std::optional<std::vector<float>> ImageDescriptor(const std::string& encoded);
int ImageDescriptorDim();

// The embedding of facts and an optional descriptor (kEmbeddingVersion).
std::vector<float> Combine(const SceneFacts& facts, const std::optional<std::vector<float>>& image);

// Number of leading embedding entries that hold the facts.
int FactsDim();

}  // namespace scadas::memory
