// Small statistics over 8-bit images (private to scadas_vision).
#pragma once

#include <opencv2/core.hpp>

namespace scadas::vision {

// Percentile q (0..1) of an 8-bit single-channel image, or of the pixels
// where `mask` is non-zero, through its histogram; 0 when no pixel counts.
int Percentile8(const cv::Mat& img, double q, const cv::Mat& mask = cv::Mat());

}  // namespace scadas::vision
