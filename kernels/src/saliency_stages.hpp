#pragma once
// Stages shared by the reference and the fast saliency paths (private to kernels/src).
// Both paths call exactly these functions for input handling, colour conversion, octave
// bookkeeping and post-processing, so that they differ only in how the scale space,
// contrasts and across-scale addition are computed.

#include <array>
#include <opencv2/core/mat.hpp>
#include <vector>

#include "vsep/kernels/saliency.hpp"

namespace vsep::saliency_detail {

/// Status of an input image (see saliency.hpp for what is accepted).
[[nodiscard]] SaliencyStatus check_input(const cv::Mat& image);

/// round(scale x size), at least 1 x 1.
[[nodiscard]] cv::Size processing_size(cv::Size input, double scale);

/// `image` at `size`: `image` itself when the size matches, else `buffer` filled by
/// cv::INTER_AREA resizing.
[[nodiscard]] const cv::Mat& resize_input(const cv::Mat& image, cv::Size size, cv::Mat& buffer);

/// The B, G, R planes of a 3-channel image (cv::split into `bgr`), or three views of a grey
/// image (R = G = B). Any depth, possibly a non-contiguous view.
void split_bgr(const cv::Mat& image, std::array<cv::Mat, 3>& bgr);

/// One opponent channel of eq. (1) as CV_32FC1 on the [0,1] input scale, from the planes of
/// split_bgr() (depth 8U, 16U or 32F).
void opponent_plane(const std::array<cv::Mat, 3>& bgr, SaliencyChannel channel, cv::Mat& plane);

/// Number of octaves used for a processing image of `size` (0 if first_octave is too large).
[[nodiscard]] int octave_count(cv::Size size, const SaliencyConfig& config);

/// sigma x 2^(s/n): the smoothing of scale s in octave pixels.
[[nodiscard]] double scale_sigma(double sigma, int s, int n);
/// Blur that takes scale s-1 of an octave to scale s: sqrt(sigma_s^2 - sigma_{s-1}^2).
[[nodiscard]] double scale_step_sigma(const SaliencyConfig& config, int s);
/// sigma_x = sqrt(sigma_s^2 - sigma_c^2) (eq. 2) for scale 0.
[[nodiscard]] double surround_sigma(const SaliencyConfig& config);

/// 2x2 mean to floor(w/2) x floor(h/2) (at least 1 x 1): the octave step.
void half_size(const cv::Mat& src, cv::Mat& dst);

/// Skips octaves 0 .. first_octave-1: each a 2 sigma_c Gaussian and a half_size(). `out` is
/// `plane` itself when first_octave is 0, else a view of one of the `scratch` buffers.
void skip_octaves(const cv::Mat& plane, const SaliencyConfig& config, std::vector<cv::Mat>& scratch,
                  cv::Mat& out);

/// Eq. (5), g: the arithmetic mean of the three conspicuity maps, into `mean`.
void mean_of(const std::array<cv::Mat, kSaliencyChannels>& conspicuity, cv::Mat& mean);

/// Buffers of finish(), reused by the fast path.
struct FinishBuffers {
  cv::Mat mean;        // in: the saliency before normalisation, first-layer size (overwritten)
  cv::Mat normalized;  // out: [0,1], input size
  std::vector<float> scratch;  // the median of `mean` (min_peak_over_median)
};

/// Min-max normalisation of `buffers.mean`, resize to `input_size`, 8-bit, histogram
/// equalisation, threshold-to-zero. Writes `buffers.normalized` and `saliency_u8`.
void finish(FinishBuffers& buffers, cv::Size input_size, const SaliencyConfig& config,
            cv::Mat& saliency_u8);

}  // namespace vsep::saliency_detail
