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
//
// Decisions where VOCUS2 or the paper leave room (both paths follow them):
//   - Octave down-sampling: the scale with smoothing 2 sigma_c of octave o is reduced by a
//     2x2 mean (cv::INTER_AREA, size floor(w/2) x floor(h/2)) to give c_{o+1,0}.
//     VOCUS2 takes every second pixel instead, which shifts octave o by (2^o - 1)/2 pixels
//     against the centre-aligned resizes of step 4; the mean keeps all layers aligned and
//     adds a negligible 0.25 px^2 of variance to a 36 px^2 blur.
//   - Octaves: as VOCUS2, octaves first_octave .. min(last_octave, floor(log2(min(w,h)))).
//     Octaves below first_octave are skipped by a 2 sigma_c blur and a 2x2 mean each.
//     The "first layer" of eq. (4) is (octave first_octave, scale 0), so the conspicuity
//     maps have the processing size when first_octave = 0.
//   - Across-scale resizing: bicubic in the reference (as VOCUS2); see the fast path below.
//   - A frame whose raw saliency range (max - min) is below min_contrast (a uniform image:
//     only rounding noise) gives an all-zero map instead of amplified noise.
//   - The processing resolution is round(processing_scale x input size), reduced with
//     cv::INTER_AREA; the default 0.25 (a quarter of the width and of the height) is what the
//     released node ran at camera rate; 1.0 runs the model at full resolution.
//
// Two implementations of the same model:
//   - reference_saliency(): the definitions literally, with cv::GaussianBlur (4 sigma
//     kernels) and bicubic across-scale resizing of every contrast map. Slow; kept for tests
//     and as the benchmark baseline.
//   - SaliencyModel::compute(): the camera path. Centre blurs are separable 3-sigma kernels;
//     the scale that feeds the next octave is blurred after the 2x2 mean, at half size;
//     each surround blur runs on a k-times coarser grid (k x k block means of the centre
//     image with replicated borders, a Gaussian with the variance left over, bilinear
//     up-sampling fused with |c - s|; k = 4 for the defaults); on-off + off-on = |c - s|
//     per layer, so eqs. (3)-(5) need one map per layer; across-scale addition sums each
//     octave's layers and up-samples octave by octave (bicubic), and at octave 0 sums the
//     three channels at once (resizing is linear), so the per-channel conspicuity maps are
//     assembled only when asked for. Buffers are reused; the channels and, inside each, the
//     layers run as TBB tasks. Agreement with the reference is tested
//     (tests/test_saliency*.cpp: Pearson >= 0.97, kept-pixel IoU >= 0.90).
//
// Input: CV_8UC3 in OpenCV's BGR order (cv::imread, the simulator; see engine/frame.hpp).
// Also handled: CV_16U (scaled by 1/65535) and CV_32F (taken as already on [0,1], must be
// finite) depths, and 1-channel grey images (R = G = B, so RG = BY = 0); non-contiguous
// views (ROIs) are read in place. Any size from 1x1 up works (tiny images give an all-zero
// map). Anything else is rejected with a status, the output left untouched.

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
