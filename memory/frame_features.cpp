#include "frame_features.hpp"

#include "embedding.hpp"
#include "frame_decode.hpp"
#include "view_signature.hpp"

namespace scadas::memory {

FrameFeatureSet DescribeFrame(const std::string& encoded) {
  FrameFeatureSet f;
  std::optional<cv::Mat> img = DecodeForFeatures(encoded);
  if (!img) return f;
  if (img->cols >= 8 && img->rows >= 4) f.descriptor = ImageDescriptorOf(*img);
  if (img->cols >= 16 && img->rows >= 9) f.signature = ViewSignatureOf(*img);
  return f;
}

const FrameFeatureSet& FrameFeatures::Of(const std::string& encoded) {
  if (!valid_ || encoded != frame_) {
    features_ = DescribeFrame(encoded);
    frame_ = encoded;
    valid_ = true;
  }
  return features_;
}

}  // namespace scadas::memory
