#include "frame_decode.hpp"

#include <opencv2/imgcodecs.hpp>

namespace scadas::memory {

std::optional<cv::Mat> DecodeFrame(const std::string& encoded, int min_width, int min_height,
                                   std::optional<cv::Size> half_size_from) {
  if (encoded.empty()) return std::nullopt;
  cv::Mat img;
  try {
    cv::Mat buf(1, static_cast<int>(encoded.size()), CV_8U, const_cast<char*>(encoded.data()));
    const bool jpeg = encoded.size() > 3 && static_cast<unsigned char>(encoded[0]) == 0xFF &&
                      static_cast<unsigned char>(encoded[1]) == 0xD8;
    if (jpeg && half_size_from) img = cv::imdecode(buf, cv::IMREAD_REDUCED_COLOR_2);
    if (!half_size_from || img.cols < half_size_from->width || img.rows < half_size_from->height) {
      img = cv::imdecode(buf, cv::IMREAD_COLOR);
    }
  } catch (const cv::Exception&) {
    return std::nullopt;
  }
  if (img.empty() || img.cols < min_width || img.rows < min_height) return std::nullopt;
  return img;
}

}  // namespace scadas::memory
