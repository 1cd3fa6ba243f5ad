#pragma once
// Bottom-up visual saliency S_l = S(C_l) of a camera frame (paper §IV-A.1): the VOCUS2
// model (Frintrop, Werner, Martín García, CVPR 2015) that the released VSEP node runs,
// followed by the released node's post-processing.
//
//   1. opponent colour space on [0,1]-scaled input, eq. (1):
//        I = (R+G+B)/3,  RG = R-G,  BY = B-(R+G)/2
//   2. per channel a centre scale space of octaves o and scales s (n per octave): the centre
//      image c_{o,s} has smoothing 2^(s/n) sigma_c in octave-o pixels; the surround s_{o,s}
//      is c_{o,s} blurred again with sigma_x 2^(s/n), sigma_x = sqrt(sigma_s^2 - sigma_c^2),
//      eq. (2); Gaussian blurs use replicated borders
//   3. on-off X = max(c - s, 0) and off-on Y = max(s - c, 0) per layer, eq. (3)
//   4. across-scale addition, eq. (4): every contrast map resized to the first layer's
//      size and averaged
//   5. conspicuity = mean of the on-off and off-on feature maps, saliency = mean of the
//      three conspicuity maps, eq. (5); min-max normalised to [0,1]
//   6. post-processing of the released node: the normalised map is resized to the input
//      size (bilinear), scaled to 0-255, histogram-equalised, and threshold-to-zero keeps
//      the values above 256 (1 - keep_top_fraction) (about the top 5 % of pixels).
// Where VOCUS2 or the paper leave room (octave down-sampling by a 2x2 mean, octave range,
// flat frames give an all-zero map, processing at round(processing_scale x input size)):
// docs/kernels/saliency.md, which also describes the camera path's approximations.
//
// Two implementations: reference_saliency(), the definitions literally (slow; tests and the
// benchmark baseline), and SaliencyModel::compute(), the camera path, tested against it
// (tests/test_saliency*.cpp: Pearson >= 0.9995 before equalisation, >= 0.97 on S_l, kept-pixel
// IoU >= 0.93; the stages both share: tests/test_saliency_stages.cpp).
//
// Input: CV_8UC3 in OpenCV's BGR order (see engine/frame.hpp); also CV_16U (scaled by 1/65535),
// CV_32F (taken as [0,1], must be finite) and 1-channel grey images; ROIs are read in place.
// Any size from 1x1 up (tiny images give an all-zero map). Anything else: a status, the
// output untouched.

#include <array>
#include <memory>
#include <opencv2/core/mat.hpp>

namespace vsep {

struct SaliencyConfig {
  // Model (VOCUS2 defaults, paper §IV-A.1).
  double center_sigma_px = 3.0;     // sigma_c, in pixels of each octave
  double surround_sigma_px = 13.0;  // sigma_s; the surround blur is sqrt(sigma_s^2 - sigma_c^2)
  int scales_per_octave = 2;        // n
  int first_octave = 0;             // first pyramid layer used
  int last_octave = 4;              // last pyramid layer used (fewer if the image is small)
  // Resolution: the model runs at round(processing_scale x input size), the map is returned
  // at the input size. 0.25 per axis as the released node; 1.0 is full resolution.
  double processing_scale = 0.25;
  // Post-processing (released node): after histogram equalisation keep values above
  // 256 (1 - keep_top_fraction), set the rest to 0.
  double keep_top_fraction = 0.05;
  // Raw saliency (on the [0,1] input scale) with max - min below this is treated as flat.
  double min_contrast = 1e-4;
  // Absolute conspicuity (beyond the released node): a kept pixel must also have a raw
  // saliency of at least this many times the frame's median raw saliency. The top fraction
  // is relative, so a frame with nothing that stands out (a plain wall and floor) still keeps
  // its most contrasted texture; this drops it. 0: off (the released node).
  double min_peak_over_median = 0.0;
  // Absolute conspicuity (beyond the released node): a kept pixel must also have a raw
  // saliency (the mean of the three conspicuity maps, eq. (5), on the [0,1] input scale:
  // a local centre-surround contrast) of at least this. Min-max normalisation makes every
  // frame's map span [0,1], so the top fraction alone labels the most contrasted patch of
  // any frame; this floor keeps only what stands out in absolute terms (measurements:
  // docs/kernels/saliency.md). 0: off (the released node).
  double min_conspicuity = 0.0;
};

/// Throws std::invalid_argument naming the first bad field.
void validate(const SaliencyConfig& config);

enum class SaliencyChannel : int { kIntensity = 0, kRedGreen = 1, kBlueYellow = 2 };
inline constexpr int kSaliencyChannels = 3;
[[nodiscard]] const char* to_string(SaliencyChannel c);

enum class SaliencyStatus {
  kOk = 0,
  kEmptyImage,       // no pixels
  kUnsupportedType,  // depth not 8U/16U/32F, or not 1 or 3 channels
  kNonFiniteInput,   // a CV_32F image with NaN or Inf
};
[[nodiscard]] const char* to_string(SaliencyStatus s);

/// Intermediate maps of one frame, for tests and inspection.
struct SaliencyMaps {
  /// Conspicuity maps epsilon^kappa (eq. 5), CV_32FC1 at the first layer's size, indexed by
  /// SaliencyChannel, on the [0,1] input scale (not normalised).
  std::array<cv::Mat, kSaliencyChannels> conspicuity;
  /// Mean of the conspicuity maps, min-max normalised to [0,1] and resized to the input
  /// size: the final map before histogram equalisation. CV_32FC1.
  cv::Mat saliency;
};

/// The reference path. `saliency_u8` receives the CV_8UC1 map S_l at the input size; `maps`
/// (optional) the intermediates. Throws std::invalid_argument for an invalid config; bad
/// input gives a status and leaves the outputs untouched. Reentrant; allocates freely.
[[nodiscard]] SaliencyStatus reference_saliency(const cv::Mat& image, const SaliencyConfig& config,
                                                cv::Mat& saliency_u8, SaliencyMaps* maps = nullptr);

/// The camera path, with buffers owned and reused across frames.
///
/// Threading: one model per thread (compute() and conspicuity() mutate the buffers). Inside
/// compute() the
/// three channels, and inside each channel the surround of every layer, run as TBB tasks in
/// the caller's arena (call it inside a tbb::task_arena to bound the threads). Every buffer
/// is written by one task and sums run in a fixed order, so the result is bit-identical for
/// any number of threads.
/// Lifetime and allocation: the buffers are sized on the first frame of a given input size
/// (and input type) and reused after that; only OpenCV's filter and resize calls still use
/// small internal scratch. The maps returned by the accessors stay valid until the next
/// compute() and are overwritten by it. A moved-from model must not be used.
class SaliencyModel {
 public:
  /// Throws std::invalid_argument for an invalid config.
  explicit SaliencyModel(const SaliencyConfig& config = {});
  ~SaliencyModel();
  SaliencyModel(SaliencyModel&&) noexcept;
  SaliencyModel& operator=(SaliencyModel&&) noexcept;
  SaliencyModel(const SaliencyModel&) = delete;
  SaliencyModel& operator=(const SaliencyModel&) = delete;

  /// S_l of `image` into `saliency_u8` (CV_8UC1, input size; reallocated only when its size
  /// or type differ). Bad input: a status, `saliency_u8` and the intermediates untouched.
  [[nodiscard]] SaliencyStatus compute(const cv::Mat& image, cv::Mat& saliency_u8);

  /// Intermediates of the last successful compute(), see SaliencyMaps. A conspicuity map is
  /// assembled on the first call after compute() (one up-sampling and sum at octave 0); the
  /// saliency is their mean up to rounding.
  [[nodiscard]] const cv::Mat& conspicuity(SaliencyChannel c) const;
  [[nodiscard]] const cv::Mat& saliency_normalized() const;
  [[nodiscard]] const SaliencyConfig& config() const { return config_; }

 private:
  struct Workspace;
  SaliencyConfig config_;
  std::unique_ptr<Workspace> ws_;
};

}  // namespace vsep
