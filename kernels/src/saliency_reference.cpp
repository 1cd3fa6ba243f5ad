// The reference saliency path: VOCUS2's definitions literally (see saliency.hpp), every blur a
// cv::GaussianBlur with OpenCV's 4-sigma kernel, every contrast map kept and resized
// bicubically to the first layer. Slow by design; the fast path is tested against it.

#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>
#include <vector>

#include "saliency_stages.hpp"
#include "vsep/kernels/saliency.hpp"

namespace vsep {
namespace {

using namespace saliency_detail;

void blur(const cv::Mat& src, cv::Mat& dst, double sigma) {
  cv::GaussianBlur(src, dst, cv::Size(), sigma, sigma, cv::BORDER_REPLICATE);
}

/// Eq. (4): across-scale addition, every map resized to the first one's size and averaged.
cv::Mat across_scale_mean(const std::vector<cv::Mat>& maps) {
  const cv::Size size = maps.front().size();
  cv::Mat sum = cv::Mat::zeros(size, CV_32FC1);
  cv::Mat resized;
  for (const cv::Mat& m : maps) {
    if (m.size() == size) {
      sum += m;
    } else {
      cv::resize(m, resized, size, 0.0, 0.0, cv::INTER_CUBIC);
      sum += resized;
    }
  }
  sum *= 1.0 / static_cast<double>(maps.size());
  return sum;
}

/// Conspicuity map of one opponent channel (eqs. 2-5, f = mean).
cv::Mat reference_conspicuity(const cv::Mat& plane, const SaliencyConfig& config) {
  const int octaves = octave_count(plane.size(), config);
  if (octaves == 0) return cv::Mat::zeros(plane.size(), CV_32FC1);
  const int n = config.scales_per_octave;

  cv::Mat base;
  std::vector<cv::Mat> scratch;
  skip_octaves(plane, config, scratch, base);

  // Centre pyramid: n scales per octave plus the extra scale (smoothing 2 sigma_c) whose
  // 2x2 mean is scale 0 of the next octave.
  std::vector<std::vector<cv::Mat>> centre(static_cast<std::size_t>(octaves),
                                           std::vector<cv::Mat>(static_cast<std::size_t>(n + 1)));
  for (int o = 0; o < octaves; ++o) {
    auto& c = centre[static_cast<std::size_t>(o)];
    for (int s = 0; s <= n; ++s) {
      auto& dst = c[static_cast<std::size_t>(s)];
      if (s == 0 && o == 0) {
        blur(base, dst, config.center_sigma_px);
      } else if (s == 0) {
        half_size(centre[static_cast<std::size_t>(o - 1)][static_cast<std::size_t>(n)], dst);
      } else {
        blur(c[static_cast<std::size_t>(s - 1)], dst, scale_step_sigma(config, s));
      }
    }
  }

  // Surround, eq. (2), and the on-off / off-on contrasts, eq. (3).
  const double sigma_x = surround_sigma(config);
  std::vector<cv::Mat> on_off, off_on;
  cv::Mat surround, diff;
  for (int o = 0; o < octaves; ++o) {
    for (int s = 0; s < n; ++s) {
      const cv::Mat& c = centre[static_cast<std::size_t>(o)][static_cast<std::size_t>(s)];
      blur(c, surround, scale_sigma(sigma_x, s, n));
      cv::subtract(c, surround, diff);
      on_off.push_back(cv::max(diff, 0.0));
      off_on.push_back(cv::max(-diff, 0.0));
    }
  }

  // Eq. (4) per polarity, then eq. (5) f: the mean of the two feature maps.
  const cv::Mat f_on_off = across_scale_mean(on_off);
  const cv::Mat f_off_on = across_scale_mean(off_on);
  cv::Mat conspicuity;
  cv::addWeighted(f_on_off, 0.5, f_off_on, 0.5, 0.0, conspicuity);
  return conspicuity;
}

}  // namespace

SaliencyStatus reference_saliency(const cv::Mat& image, const SaliencyConfig& config,
                                  cv::Mat& saliency_u8, SaliencyMaps* maps) {
  validate(config);
  const SaliencyStatus status = check_input(image);
  if (status != SaliencyStatus::kOk) return status;

  cv::Mat buffer;
  const cv::Mat& input =
      resize_input(image, processing_size(image.size(), config.processing_scale), buffer);

  std::array<cv::Mat, 3> bgr;
  split_bgr(input, bgr);
  std::array<cv::Mat, kSaliencyChannels> conspicuity;
  cv::Mat plane;
  for (int ch = 0; ch < kSaliencyChannels; ++ch) {
    opponent_plane(bgr, static_cast<SaliencyChannel>(ch), plane);
    conspicuity[static_cast<std::size_t>(ch)] = reference_conspicuity(plane, config);
  }

  FinishBuffers buffers;
  mean_of(conspicuity, buffers.mean);
  cv::Mat out;
  finish(buffers, image.size(), config, out);
  saliency_u8 = out;
  if (maps != nullptr) {
    maps->conspicuity = conspicuity;
    maps->saliency = buffers.normalized;
  }
  return SaliencyStatus::kOk;
}

}  // namespace vsep
