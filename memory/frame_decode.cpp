#include "frame_decode.hpp"

#include <opencv2/imgcodecs.hpp>

#include "scadas/core/image_header.hpp"

namespace scadas::memory {

std::optional<cv::Mat> DecodeForFeatures(const std::string& encoded) {
  if (encoded.empty()) return std::nullopt;
  // The same size limit as every frame decoder: a frame too big to decode
  // safely is no frame.
  if (!CheckImagePixels(SniffImageHeader(encoded)).ok()) return std::nullopt;
  cv::Mat img;
  try {
    cv::Mat buf(1, static_cast<int>(encoded.size()), CV_8U, const_cast<char*>(encoded.data()));
    const bool jpeg = encoded.size() > 3 && static_cast<unsigned char>(encoded[0]) == 0xFF &&
                      static_cast<unsigned char>(encoded[1]) == 0xD8;
    if (jpeg) img = cv::imdecode(buf, cv::IMREAD_REDUCED_COLOR_2);
    if (img.cols < 160 || img.rows < 120) img = cv::imdecode(buf, cv::IMREAD_COLOR);
  } catch (const cv::Exception&) {
    return std::nullopt;
  }
  if (img.empty()) return std::nullopt;
  return img;
}

}  // namespace scadas::memory
