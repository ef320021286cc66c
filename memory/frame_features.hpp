// What the memory takes from one camera frame, worked out once. Private to
// memory/.
//
// A recommendation turn hands the memory the same frame up to three times:
// RecallSameView (may vision be skipped?), Recall (what did the driver choose
// here?) and RecordScene (store what was seen). Each used to decode and
// describe it again: three JPEG decodes a turn, most of what the memory cost
// a turn (README: memory bench). FrameFeatures decodes a frame once, takes
// both the image descriptor and the view signature from that decode, and
// keeps them while the same frame is asked about again.
#pragma once

#include <optional>
#include <string>
#include <vector>

namespace scadas::memory {

struct FrameFeatureSet {
  std::optional<std::vector<float>> descriptor;  // embedding.hpp; nullopt: no frame
  std::optional<std::vector<float>> signature;   // view_signature.hpp
};

// Both features of one decode (each nullopt when the frame does not decode
// or is too small for it).
FrameFeatureSet DescribeFrame(const std::string& encoded);

class FrameFeatures {
 public:
  // The features of `encoded`, computed on the first ask and kept until
  // another frame is asked about (compared byte for byte: a frame is tens of
  // kB, the compare a few microseconds).
  const FrameFeatureSet& Of(const std::string& encoded);

 private:
  bool valid_ = false;
  std::string frame_;
  FrameFeatureSet features_;
};

}  // namespace scadas::memory
