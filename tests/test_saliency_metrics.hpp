#pragma once
// Agreement measures of two saliency maps, shared by the saliency test binaries.

#include <cmath>
#include <opencv2/core.hpp>

namespace vsep::test {

// The fast path against the reference, on every test image, at what the code achieves
// (issue 28; issue 3's targets were Pearson >= 0.97 everywhere and IoU >= 0.90).
// - On the normalised map before equalisation (and on the conspicuity maps): the paths
//   differ by float rounding and the fast path's separable blurs; measured >= 0.99989 over the
//   19 cases of test_saliency and test_saliency_photos (2026-12-25), so 1 - r may grow 4x.
inline constexpr double kMinPearson = 0.9995;
// - On S_l itself: histogram equalisation and the threshold to zero turn a tiny difference at
//   the threshold into a whole kept pixel; measured >= 0.9741 (small surround).
inline constexpr double kMinPearsonSl = 0.97;
// - Kept (non-zero) pixels of S_l: measured >= 0.9495 (small surround); 0.93 leaves 1 - IoU
//   room to grow by 40 % on another CPU (OpenCV picks its SIMD code at run time).
inline constexpr double kMinKeptIoU = 0.93;

/// Pearson correlation of two single-channel maps of the same size (any depth).
[[nodiscard]] inline double pearson(const cv::Mat& a, const cv::Mat& b) {
  CV_Assert(a.size() == b.size() && a.channels() == 1 && b.channels() == 1);
  cv::Mat fa, fb;
  a.convertTo(fa, CV_64F);
  b.convertTo(fb, CV_64F);
  cv::Scalar mean_a, sd_a, mean_b, sd_b;
  cv::meanStdDev(fa, mean_a, sd_a);
  cv::meanStdDev(fb, mean_b, sd_b);
  if (sd_a[0] == 0.0 || sd_b[0] == 0.0) return (sd_a[0] == sd_b[0]) ? 1.0 : 0.0;
  const cv::Mat centred_a = fa - mean_a[0];
  const cv::Mat centred_b = fb - mean_b[0];
  return cv::mean(centred_a.mul(centred_b))[0] / (sd_a[0] * sd_b[0]);
}

/// Intersection over union of the non-zero pixels (1 if both are empty).
[[nodiscard]] inline double kept_iou(const cv::Mat& a, const cv::Mat& b) {
  const cv::Mat ka = a > 0, kb = b > 0;
  const double inter = cv::countNonZero(ka & kb);
  const double uni = cv::countNonZero(ka | kb);
  return uni == 0.0 ? 1.0 : inter / uni;
}

[[nodiscard]] inline double kept_fraction(const cv::Mat& s) {
  return static_cast<double>(cv::countNonZero(s)) / static_cast<double>(s.total());
}

}  // namespace vsep::test
