#include "frame_decode.hpp"

#include <opencv2/imgcodecs.hpp>

namespace scadas::memory {

std::optional<cv::Mat> DecodeFrame(const std::string& encoded, int min_width, int min_height) {
  if (encoded.empty()) return std::nullopt;
  cv::Mat img;
  try {
    cv::Mat buf(1, static_cast<int>(encoded.size()), CV_8U, const_cast<char*>(encoded.data()));
    img = cv::imdecode(buf, cv::IMREAD_COLOR);
  } catch (const cv::Exception&) {
    return std::nullopt;
  }
  if (img.empty() || img.cols < min_width || img.rows < min_height) return std::nullopt;
  return img;
}

}  // namespace scadas::memory
