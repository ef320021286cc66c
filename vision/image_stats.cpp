#include "image_stats.hpp"

namespace scadas::vision {

int Percentile8(const cv::Mat& img, double q, const cv::Mat& mask) {
  int hist[256] = {0};
  int n = 0;
  for (int y = 0; y < img.rows; ++y) {
    const uchar* p = img.ptr<uchar>(y);
    const uchar* m = mask.empty() ? nullptr : mask.ptr<uchar>(y);
    for (int x = 0; x < img.cols; ++x) {
      if (m && !m[x]) continue;
      ++hist[p[x]];
      ++n;
    }
  }
  if (n == 0) return 0;
  int target = static_cast<int>(q * (n - 1));
  int acc = 0;
  for (int v = 0; v < 256; ++v) {
    acc += hist[v];
    if (acc > target) return v;
  }
  return 255;
}

}  // namespace scadas::vision
