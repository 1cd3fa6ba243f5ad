#pragma once
// Agreement measures of two saliency maps, shared by the saliency test binaries.

#include <cmath>
#include <opencv2/core.hpp>

namespace vsep::test {

// Targets of issue #3 for the fast path against the reference, on every test image.
// Pearson is checked on the normalised map before equalisation and on S_l itself.
inline constexpr double kMinPearson = 0.97;
inline constexpr double kMinKeptIoU = 0.90;  // of the kept (non-zero) pixels of S_l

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
