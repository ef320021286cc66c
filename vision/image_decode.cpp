#include "image_decode.hpp"

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

namespace scadas::vision {

Result<DecodedImage> DecodeFrame(const std::string& bytes, int min_width, int min_side) {
  if (bytes.empty()) return Status::InvalidArgument("empty file, not an image");
  DecodedImage out;
  out.header = SniffImageHeader(bytes);
  const ImageHeader& h = out.header;
  auto size_text = [](int w, int ht) { return std::to_string(w) + "x" + std::to_string(ht); };
  if (h.width > 0 && h.height > 0) {
    if (Status too_big = CheckImagePixels(h); !too_big.ok()) return too_big;
    if (h.width < min_side || h.height < min_side) {
      return Status::InvalidArgument("image is " + size_text(h.width, h.height) +
                                     " pixels; at least " + size_text(min_side, min_side) +
                                     " is needed to analyse a scene");
    }
  }
  int flags = cv::IMREAD_COLOR;
  if (h.format == ImageFormat::kJpeg && h.width > 0) {
    // Reduce only as far as both sides stay comfortably above the minimum.
    auto fits = [&](int f) { return h.width >= f * min_width && h.height >= f * 4 * min_side; };
    if (fits(8)) {
      flags = cv::IMREAD_REDUCED_COLOR_8;
    } else if (fits(4)) {
      flags = cv::IMREAD_REDUCED_COLOR_4;
    } else if (fits(2)) {
      flags = cv::IMREAD_REDUCED_COLOR_2;
    }
  }
  try {
    cv::Mat raw(1, static_cast<int>(bytes.size()), CV_8UC1,
                const_cast<char*>(bytes.data()));  // imdecode only reads
    out.bgr = cv::imdecode(raw, flags);
  } catch (const cv::Exception& e) {
    return Status::InvalidArgument(std::string("cannot decode the image: ") + e.what());
  }
  if (out.bgr.empty()) {
    if (h.format == ImageFormat::kUnknown) {
      return Status::InvalidArgument("not an image (no JPEG, PNG or BMP signature)");
    }
    return Status::InvalidArgument(std::string("cannot decode the image") +
                                   (h.truncated ? " (truncated JPEG)" : " (corrupt data)"));
  }
  if (out.bgr.depth() != CV_8U) {
    cv::Mat tmp;
    out.bgr.convertTo(tmp, CV_8U, out.bgr.depth() == CV_16U ? 1.0 / 257 : 1.0);
    out.bgr = tmp;
  }
  if (out.bgr.channels() == 1) {
    cv::cvtColor(out.bgr, out.bgr, cv::COLOR_GRAY2BGR);
  } else if (out.bgr.channels() == 4) {
    cv::cvtColor(out.bgr, out.bgr, cv::COLOR_BGRA2BGR);
  }
  out.source_width = h.width > 0 ? h.width : out.bgr.cols;
  out.source_height = h.height > 0 ? h.height : out.bgr.rows;
  if (out.bgr.cols < min_side || out.bgr.rows < min_side) {
    return Status::InvalidArgument("image is " + size_text(out.bgr.cols, out.bgr.rows) +
                                   " pixels; at least " + size_text(min_side, min_side) +
                                   " is needed to analyse a scene");
  }
  return out;
}

}  // namespace scadas::vision
