// The fast saliency path (SaliencyModel). Same model and shared stages as the reference
// (saliency_reference.cpp); what differs is explained in saliency.hpp and below.

#include "vsep/kernels/saliency.hpp"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <cmath>
#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>
#include <vector>

#include "saliency_stages.hpp"

namespace vsep {
namespace {

using namespace saliency_detail;

// Centre blurs use kernels truncated at this many sigmas (the reference: OpenCV's 4). The
// Gaussian mass beyond 3 sigma is 0.27 %; the kernel is renormalised.
constexpr double kKernelRadiusSigmas = 3.0;
// The surround is blurred on a grid k times coarser, k the largest power of two that leaves
// at least this many coarse pixels of sigma (so bilinear up-sampling stays accurate).
constexpr double kMinCoarseSigma = 3.0;
constexpr int kMaxSurroundFactor = 8;
// A layer with at least this smoothing (octave pixels) is 2x2-averaged before the blur that
// takes it to the next octave: its spectrum at the half-size Nyquist rate is exp(-pi^2 sigma^2
// / 8) < 1 % of DC. (The default's sigma is 3 sqrt(2).)
constexpr double kMinSigmaToSampleFirst = 2.0;

cv::Mat gaussian_kernel(double sigma) {
  const int radius = std::max(1, static_cast<int>(std::ceil(kKernelRadiusSigmas * sigma)));
  return cv::getGaussianKernel(2 * radius + 1, sigma, CV_32F);
}

void separable_blur(const cv::Mat& src, cv::Mat& dst, const cv::Mat& kernel) {
  cv::sepFilter2D(src, dst, CV_32F, kernel, kernel, cv::Point(-1, -1), 0.0, cv::BORDER_REPLICATE);
}

/// How the surround of one scale is computed: on a grid `factor` times coarser with the
/// Gaussian `kernel` (sigma in coarse pixels), or at full octave resolution if factor == 1.
struct SurroundPlan {
  int factor = 1;
  cv::Mat kernel;
};

SurroundPlan plan_surround(double sigma_x) {
  SurroundPlan plan;
  while (plan.factor * 2 <= kMaxSurroundFactor &&
         sigma_x / static_cast<double>(plan.factor * 2) >= kMinCoarseSigma) {
    plan.factor *= 2;
  }
  const double k = plan.factor;
  // Variance budget in octave pixels: a k x k block mean adds (k^2 - 1)/12, bilinear
  // up-sampling from the k-grid (sample phases (i + 1/2)/k) adds k^2/6 + 1/12 on average;
  // together k^2/4 for even k. The coarse Gaussian supplies the rest.
  const double extra = plan.factor == 1 ? 0.0 : k * k / 4.0;
  plan.kernel = gaussian_kernel(std::sqrt(sigma_x * sigma_x - extra) / k);
  return plan;
}

/// Buffers of one layer (octave o, scale s) of one channel.
struct LayerWork {
  cv::Mat contrast;         // |c - s|: on-off + off-on of eq. (3)
  cv::Mat coarse, blurred;  // block means of c and their blur, on the coarse grid
  cv::Mat rows_x;           // `blurred` up-sampled along x: coarse rows x octave width
  cv::Mat full;             // the surround, when the plan's factor is 1
  std::vector<float> row_sum, weight_x;
  std::vector<int> index_x;
};

/// Buffers of one octave of one channel. Sizes differ between octaves, so each octave keeps
/// its own and nothing is reallocated after the first frame of a size.
struct OctaveWork {
  std::vector<cv::Mat> centre;    // [s], s = 0..n-1
  cv::Mat half;                   // the previous octave's last scale, halved or blurred
  cv::Mat fused;                  // across-scale sum of this and the coarser octaves
  std::vector<LayerWork> layers;  // [s]
};

/// Buffers of one opponent channel.
struct ChannelWork {
  cv::Mat plane, base;           // base: the plane at octave first_octave
  std::vector<cv::Mat> skipped;  // octaves below first_octave
  int octave_count = 0;
  std::vector<OctaveWork> octaves;
  cv::Mat conspicuity;  // assembled on request, see Workspace::assemble()
  bool conspicuity_ready = false;
};

/// k x k block means of `c` with replicated borders, on a grid offset by one block (so that
/// every up-sampling tap of layer_contrast() lies inside it).
void block_means(const cv::Mat& c, int k, cv::Mat& coarse, std::vector<float>& row_sum) {
  const int w = c.cols, h = c.rows;
  const int pad = k;
  const int cw = (w + 2 * k + k - 1) / k, chh = (h + 2 * k + k - 1) / k;
  coarse.create(chh, cw, CV_32FC1);
  row_sum.resize(static_cast<std::size_t>(w));
  float* sum_row = row_sum.data();
  const float inv = 1.0f / static_cast<float>(k * k);
  for (int j = 0; j < chh; ++j) {
    std::fill(row_sum.begin(), row_sum.end(), 0.0f);
    for (int dy = 0; dy < k; ++dy) {
      const float* src = c.ptr<float>(std::clamp(j * k - pad + dy, 0, h - 1));
      for (int x = 0; x < w; ++x)
        sum_row[x] += src[x];
    }
    float* dst = coarse.ptr<float>(j);
    for (int i = 0; i < cw; ++i) {
      float sum = 0.0f;
      for (int dx = 0; dx < k; ++dx)
        sum += sum_row[std::clamp(i * k - pad + dx, 0, w - 1)];
      dst[i] = sum * inv;
    }
  }
}

void abs_difference(const float* c, const float* s, float* out, int n) {
  for (int x = 0; x < n; ++x)
    out[x] = std::abs(c[x] - s[x]);
}

/// w.contrast = |c - s|, s the surround of the centre image c (eq. 2 with sigma_x of the plan).
void layer_contrast(const cv::Mat& c, const SurroundPlan& plan, LayerWork& w) {
  const int width = c.cols, height = c.rows;
  w.contrast.create(c.size(), CV_32FC1);
  if (plan.factor == 1) {
    separable_blur(c, w.full, plan.kernel);
    for (int y = 0; y < height; ++y) {
      abs_difference(c.ptr<float>(y), w.full.ptr<float>(y), w.contrast.ptr<float>(y), width);
    }
    return;
  }

  const int k = plan.factor;
  block_means(c, k, w.coarse, w.row_sum);
  separable_blur(w.coarse, w.blurred, plan.kernel);

  // Octave pixel x sits at coarse coordinate (x + pad - (k-1)/2) / k, pad = k. Bilinear
  // up-sampling, first along x for every coarse row, then along y per octave row.
  const double offset = (static_cast<double>(k) + 1.0) / 2.0;
  const double inv_k = 1.0 / static_cast<double>(k);
  w.index_x.resize(static_cast<std::size_t>(width));
  w.weight_x.resize(static_cast<std::size_t>(width));
  for (int x = 0; x < width; ++x) {
    const double u = (static_cast<double>(x) + offset) * inv_k;
    const double u0 = std::floor(u);
    w.index_x[static_cast<std::size_t>(x)] = static_cast<int>(u0);
    w.weight_x[static_cast<std::size_t>(x)] = static_cast<float>(u - u0);
  }
  w.rows_x.create(w.blurred.rows, width, CV_32FC1);
  const int* ix = w.index_x.data();
  const float* wx = w.weight_x.data();
  for (int j = 0; j < w.blurred.rows; ++j) {
    const float* src = w.blurred.ptr<float>(j);
    float* dst = w.rows_x.ptr<float>(j);
    for (int x = 0; x < width; ++x) {
      const float a = src[ix[x]], b = src[ix[x] + 1];
      dst[x] = a + wx[x] * (b - a);
    }
  }
  for (int y = 0; y < height; ++y) {
    const double v = (static_cast<double>(y) + offset) * inv_k;
    const double v0 = std::floor(v);
    const float wy = static_cast<float>(v - v0);
    const float* r0 = w.rows_x.ptr<float>(static_cast<int>(v0));
    const float* r1 = w.rows_x.ptr<float>(static_cast<int>(v0) + 1);
    const float* cp = c.ptr<float>(y);
    float* out = w.contrast.ptr<float>(y);
    for (int x = 0; x < width; ++x)
      out[x] = std::abs(cp[x] - (r0[x] + wy * (r1[x] - r0[x])));
  }
}

}  // namespace

struct SaliencyModel::Workspace {
  cv::Mat resized;             // the input at the processing size, when it differs from it
  std::array<cv::Mat, 3> bgr;  // planes of the processing image (views of it if grey)
  std::array<ChannelWork, kSaliencyChannels> channels;
  cv::Mat octave1_sum;  // sum over the channels of their octave-1 across-scale sums
  cv::Mat up;           // an octave-1 sum up-sampled to octave 0
  FinishBuffers finish;
  // Kernels and plans, fixed by the config.
  cv::Mat centre_kernel;                     // sigma_c, octave 0 scale 0
  std::vector<cv::Mat> step_kernels;         // [s], s = 1..n-1: scale s-1 -> s
  cv::Mat next_octave_kernel;                // scale n-1 -> n
  bool blur_after_half = true;               // next_octave_kernel applies after the 2x2 mean
  std::vector<SurroundPlan> surround_plans;  // [s]

  explicit Workspace(const SaliencyConfig& config) {
    const int n = config.scales_per_octave;
    centre_kernel = gaussian_kernel(config.center_sigma_px);
    step_kernels.resize(static_cast<std::size_t>(n));
    for (int s = 1; s < n; ++s) {
      step_kernels[static_cast<std::size_t>(s)] = gaussian_kernel(scale_step_sigma(config, s));
    }
    // Blurring after the 2x2 mean instead of before (at a quarter of the pixels): the blur
    // commutes with the mean, and when scale n-1 is smooth enough it is band-limited below
    // the half-size Nyquist rate, so sampling first loses nothing. Half-size pixels: sigma/2.
    const double step = scale_step_sigma(config, n);
    blur_after_half = scale_sigma(config.center_sigma_px, n - 1, n) >= kMinSigmaToSampleFirst;
    next_octave_kernel = gaussian_kernel(blur_after_half ? step / 2.0 : step);
    const double sigma_x = surround_sigma(config);
    for (int s = 0; s < n; ++s) {
      surround_plans.push_back(plan_surround(scale_sigma(sigma_x, s, n)));
    }
  }

  /// Centre scale space of one channel (eq. 2), octave by octave.
  void centre_pyramid(ChannelWork& w, int octaves, int n) const {
    w.octaves.resize(static_cast<std::size_t>(octaves));
    for (int o = 0; o < octaves; ++o) {
      OctaveWork& ow = w.octaves[static_cast<std::size_t>(o)];
      auto& c = ow.centre;
      c.resize(static_cast<std::size_t>(n));
      ow.layers.resize(static_cast<std::size_t>(n));
      if (o == 0) {
        separable_blur(w.base, c[0], centre_kernel);
      } else {
        const cv::Mat& last =
            w.octaves[static_cast<std::size_t>(o - 1)].centre[static_cast<std::size_t>(n - 1)];
        if (blur_after_half) {
          half_size(last, ow.half);
          separable_blur(ow.half, c[0], next_octave_kernel);
        } else {
          separable_blur(last, ow.half, next_octave_kernel);
          half_size(ow.half, c[0]);
        }
      }
      for (int s = 1; s < n; ++s) {
        separable_blur(c[static_cast<std::size_t>(s - 1)], c[static_cast<std::size_t>(s)],
                       step_kernels[static_cast<std::size_t>(s)]);
      }
    }
  }

  void conspicuity_of(const SaliencyConfig& config, int ch) {
    ChannelWork& w = channels[static_cast<std::size_t>(ch)];
    opponent_plane(bgr, static_cast<SaliencyChannel>(ch), w.plane);
    const int octaves = octave_count(w.plane.size(), config);
    w.octave_count = octaves;
    w.conspicuity_ready = false;
    if (octaves == 0) return;
    skip_octaves(w.plane, config, w.skipped, w.base);
    const int n = config.scales_per_octave;
    centre_pyramid(w, octaves, n);

    // The layers are independent: one task each (each writes only its own buffers).
    tbb::parallel_for(tbb::blocked_range<int>(0, octaves * n, 1),
                      [&](const tbb::blocked_range<int>& r) {
                        for (int i = r.begin(); i < r.end(); ++i) {
                          OctaveWork& ow = w.octaves[static_cast<std::size_t>(i / n)];
                          const auto s = static_cast<std::size_t>(i % n);
                          layer_contrast(ow.centre[s], surround_plans[s], ow.layers[s]);
                        }
                      });

    // Eq. (4) for both polarities at once: sum the layers of each octave and up-sample octave
    // by octave from the coarsest, down to octave 1. Octave 0 (full size) is summed over the
    // channels at once by saliency_mean(); conspicuity maps are assembled only on request.
    for (int o = octaves - 1; o >= 1; --o) {
      OctaveWork& ow = w.octaves[static_cast<std::size_t>(o)];
      if (o == octaves - 1) {
        ow.fused.create(ow.centre[0].size(), CV_32FC1);
        ow.fused.setTo(0.0f);
      } else {
        cv::resize(w.octaves[static_cast<std::size_t>(o + 1)].fused, ow.fused, ow.centre[0].size(),
                   0.0, 0.0, cv::INTER_CUBIC);
      }
      for (const LayerWork& layer : ow.layers)
        ow.fused += layer.contrast;
    }
  }

  /// dst = factor (up + sum of the octave-0 layers of `channels`), row by row; `up` may be
  /// empty (a single octave).
  static void sum_octave0(const cv::Mat& up, const std::vector<const LayerWork*>& layers,
                          float factor, cv::Mat& dst) {
    const int cols = dst.cols;
    tbb::parallel_for(
        tbb::blocked_range<int>(0, dst.rows, 16), [&](const tbb::blocked_range<int>& r) {
          for (int y = r.begin(); y < r.end(); ++y) {  // row by row: the passes stay in L1
            float* d = dst.ptr<float>(y);
            if (up.empty()) {
              std::fill(d, d + cols, 0.0f);
            } else {
              const float* u = up.ptr<float>(y);
              std::copy(u, u + cols, d);
            }
            for (const LayerWork* layer : layers) {
              const float* l = layer->contrast.ptr<float>(y);
              for (int x = 0; x < cols; ++x)
                d[x] += l[x];
            }
            for (int x = 0; x < cols; ++x)
              d[x] *= factor;
          }
        });
  }

  /// Eqs. (4)-(5) at octave 0 for the mean of the three channels: one up-sampling of the
  /// summed octave-1 maps instead of one per channel (the resize is linear).
  void saliency_mean(const SaliencyConfig& config, cv::Mat& mean) {
    const int octaves = channels[0].octave_count;
    if (octaves == 0) {
      mean.create(channels[0].plane.size(), CV_32FC1);
      mean.setTo(0.0f);
      return;
    }
    const cv::Size size = channels[0].octaves[0].centre[0].size();
    mean.create(size, CV_32FC1);
    if (octaves > 1) {
      octave1_sum.create(channels[0].octaves[1].fused.size(), CV_32FC1);
      cv::add(channels[0].octaves[1].fused, channels[1].octaves[1].fused, octave1_sum);
      octave1_sum += channels[2].octaves[1].fused;
      cv::resize(octave1_sum, up, size, 0.0, 0.0, cv::INTER_CUBIC);
    }
    layer_list.clear();
    for (const ChannelWork& w : channels) {
      for (const LayerWork& layer : w.octaves[0].layers)
        layer_list.push_back(&layer);
    }
    sum_octave0(octaves > 1 ? up : cv::Mat(), layer_list, layer_scale(config, octaves) / 3.0f,
                mean);
  }

  /// The conspicuity map of one channel (eq. 5, f), assembled from the kept octave sums.
  const cv::Mat& assemble(const SaliencyConfig& config, int ch) {
    ChannelWork& w = channels[static_cast<std::size_t>(ch)];
    if (w.conspicuity_ready) return w.conspicuity;
    if (w.octave_count == 0) {
      w.conspicuity.create(w.plane.size(), CV_32FC1);
      w.conspicuity.setTo(0.0f);
    } else {
      const OctaveWork& first = w.octaves[0];
      w.conspicuity.create(first.centre[0].size(), CV_32FC1);
      if (w.octave_count > 1) {
        cv::resize(w.octaves[1].fused, up, first.centre[0].size(), 0.0, 0.0, cv::INTER_CUBIC);
      }
      layer_list.clear();
      for (const LayerWork& layer : first.layers)
        layer_list.push_back(&layer);
      sum_octave0(w.octave_count > 1 ? up : cv::Mat(), layer_list,
                  layer_scale(config, w.octave_count), w.conspicuity);
    }
    w.conspicuity_ready = true;
    return w.conspicuity;
  }

  /// 1 / (2 L): the mean over the L layers (eq. 4) of the two polarities (eq. 5, f).
  static float layer_scale(const SaliencyConfig& config, int octaves) {
    return static_cast<float>(1.0 / (2.0 * octaves * config.scales_per_octave));
  }

  std::vector<const LayerWork*> layer_list;  // reused storage
};

SaliencyModel::SaliencyModel(const SaliencyConfig& config) : config_(config) {
  validate(config_);
  ws_ = std::make_unique<Workspace>(config_);
}

SaliencyModel::~SaliencyModel() = default;
SaliencyModel::SaliencyModel(SaliencyModel&&) noexcept = default;
SaliencyModel& SaliencyModel::operator=(SaliencyModel&&) noexcept = default;

SaliencyStatus SaliencyModel::compute(const cv::Mat& image, cv::Mat& saliency_u8) {
  const SaliencyStatus status = check_input(image);
  if (status != SaliencyStatus::kOk) return status;
  Workspace& ws = *ws_;
  split_bgr(
      resize_input(image, processing_size(image.size(), config_.processing_scale), ws.resized),
      ws.bgr);

  // One task per channel, with one nested task per layer: every buffer is written by one
  // task and summed in a fixed order, so the result does not depend on the thread count.
  tbb::parallel_for(tbb::blocked_range<int>(0, kSaliencyChannels, 1),
                    [&](const tbb::blocked_range<int>& r) {
                      for (int ch = r.begin(); ch < r.end(); ++ch)
                        ws.conspicuity_of(config_, ch);
                    });
  ws.saliency_mean(config_, ws.finish.mean);
  finish(ws.finish, image.size(), config_, saliency_u8);
  if (image.channels() == 1) ws.bgr = {};  // do not keep the caller's image alive
  return SaliencyStatus::kOk;
}

const cv::Mat& SaliencyModel::conspicuity(SaliencyChannel c) const {
  return ws_->assemble(config_, static_cast<int>(c));
}

const cv::Mat& SaliencyModel::saliency_normalized() const {
  return ws_->finish.normalized;
}

}  // namespace vsep
