// What an encoded camera frame's header says, read without decoding it, and
// the size limit every decoder of frames applies (vision's analyser, memory's
// descriptors): a frame bigger than that is refused before any pixel is
// allocated, so a hostile or broken file cannot take the process's memory.
#pragma once

#include <string>

#include "scadas/core/status.hpp"

namespace scadas {

enum class ImageFormat { kUnknown, kJpeg, kPng, kBmp };

struct ImageHeader {
  ImageFormat format = ImageFormat::kUnknown;
  int width = 0, height = 0;  // 0 when the header does not say (or is cut)
  bool truncated = false;     // JPEG without an end-of-image marker
};

ImageHeader SniffImageHeader(const std::string& bytes);

// At most this many pixels are decoded.
inline constexpr double kMaxImagePixels = 200e6;

// kInvalidArgument naming the size when the header says the image is larger
// than kMaxImagePixels; ok when it is not, or when the header does not say.
Status CheckImagePixels(const ImageHeader& header);

}  // namespace scadas
