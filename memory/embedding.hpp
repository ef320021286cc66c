// The embedding's parts, private to memory/: the image descriptor is stored
// on its own so a new embedding version can be computed without the frame.
#pragma once

#include <opencv2/core.hpp>
#include <optional>
#include <string>
#include <vector>

#include "scadas/core/scene.hpp"

namespace scadas::memory {

// Colour thumbnail + colour histogram + edge orientation histogram of an
// encoded image (decoded by DecodeForFeatures); nullopt when it does not
// decode or is smaller than 8x4.
std::optional<std::vector<float>> ImageDescriptor(const std::string& encoded);
// The same of a decoded BGR image of at least 8x4 pixels.
std::vector<float> ImageDescriptorOf(const cv::Mat& bgr);
int ImageDescriptorDim();

// The embedding of facts and an optional descriptor (kEmbeddingVersion).
std::vector<float> Combine(const SceneFacts& facts, const std::optional<std::vector<float>>& image);

// Number of leading embedding entries that hold the facts.
int FactsDim();

// Similarity() of two embeddings of EmbeddingDim() floats each, read in
// place (Recall scores index results without copying their vectors).
double SimilarityOf(const float* a, const float* b);

}  // namespace scadas::memory
