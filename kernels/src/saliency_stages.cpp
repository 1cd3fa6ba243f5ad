#include "saliency_stages.hpp"

#include <algorithm>
#include <bit>
#include <cmath>
#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>
#include <stdexcept>
#include <string>

namespace vsep {

namespace {

void require(bool ok, const char* field, const std::string& expectation) {
  if (!ok) throw std::invalid_argument(std::string("SaliencyConfig.") + field + ": " + expectation);
}

}  // namespace

void validate(const SaliencyConfig& c) {
  require(std::isfinite(c.center_sigma_px) && c.center_sigma_px > 0.0 && c.center_sigma_px <= 64.0,
          "center_sigma_px", "must be in (0, 64]");
  require(std::isfinite(c.surround_sigma_px) && c.surround_sigma_px > c.center_sigma_px &&
              c.surround_sigma_px <= 256.0,
          "surround_sigma_px", "must be greater than center_sigma_px and at most 256");
  require(c.scales_per_octave >= 1 && c.scales_per_octave <= 8, "scales_per_octave",
          "must be in [1, 8]");
  require(c.first_octave >= 0 && c.first_octave <= 16, "first_octave", "must be in [0, 16]");
  require(c.last_octave >= c.first_octave && c.last_octave <= 16, "last_octave",
          "must be in [first_octave, 16]");
  require(
      std::isfinite(c.processing_scale) && c.processing_scale > 0.0 && c.processing_scale <= 1.0,
      "processing_scale", "must be in (0, 1]");
  require(
      std::isfinite(c.keep_top_fraction) && c.keep_top_fraction > 0.0 && c.keep_top_fraction <= 1.0,
      "keep_top_fraction", "must be in (0, 1]");
  require(std::isfinite(c.min_contrast) && c.min_contrast >= 0.0, "min_contrast",
          "must be finite and >= 0");
  require(std::isfinite(c.min_peak_over_median) && c.min_peak_over_median >= 0.0,
          "min_peak_over_median", "must be finite and >= 0");
  require(std::isfinite(c.min_conspicuity) && c.min_conspicuity >= 0.0, "min_conspicuity",
          "must be finite and >= 0");
}

const char* to_string(SaliencyChannel c) {
  switch (c) {
    case SaliencyChannel::kIntensity:
      return "intensity";
    case SaliencyChannel::kRedGreen:
      return "red-green";
    case SaliencyChannel::kBlueYellow:
      return "blue-yellow";
  }
  return "?";
}

const char* to_string(SaliencyStatus s) {
  switch (s) {
    case SaliencyStatus::kOk:
      return "ok";
    case SaliencyStatus::kEmptyImage:
      return "empty image";
    case SaliencyStatus::kUnsupportedType:
      return "unsupported image type (expected 1 or 3 channels of 8-bit, 16-bit or 32-bit float)";
    case SaliencyStatus::kNonFiniteInput:
      return "float image with NaN or Inf values";
  }
  return "?";
}

namespace saliency_detail {

SaliencyStatus check_input(const cv::Mat& image) {
  if (image.empty() || image.total() == 0) return SaliencyStatus::kEmptyImage;
  const int depth = image.depth();
  const int channels = image.channels();
  if (image.dims != 2 || (depth != CV_8U && depth != CV_16U && depth != CV_32F) ||
      (channels != 1 && channels != 3)) {
    return SaliencyStatus::kUnsupportedType;
  }
  if (depth == CV_32F && !cv::checkRange(image, /*quiet=*/true)) {
    return SaliencyStatus::kNonFiniteInput;
  }
  return SaliencyStatus::kOk;
}

cv::Size processing_size(cv::Size input, double scale) {
  const auto scaled = [scale](int v) {
    return std::max(1, static_cast<int>(std::lround(static_cast<double>(v) * scale)));
  };
  return {scaled(input.width), scaled(input.height)};
}

const cv::Mat& resize_input(const cv::Mat& image, cv::Size size, cv::Mat& buffer) {
  if (image.size() == size) return image;
  cv::resize(image, buffer, size, 0.0, 0.0, cv::INTER_AREA);
  return buffer;
}

void split_bgr(const cv::Mat& image, std::array<cv::Mat, 3>& bgr) {
  if (image.channels() == 1) {
    bgr = {image, image, image};
  } else {
    cv::split(image, bgr.data());
  }
}

namespace {

template <typename T>
void opponent_rows(const std::array<cv::Mat, 3>& bgr, SaliencyChannel channel, float scale,
                   cv::Mat& plane) {
  const int w = plane.cols;
  for (int y = 0; y < plane.rows; ++y) {
    const T* b = bgr[0].ptr<T>(y);
    const T* g = bgr[1].ptr<T>(y);
    const T* r = bgr[2].ptr<T>(y);
    float* o = plane.ptr<float>(y);
    switch (channel) {  // eq. (1)
      case SaliencyChannel::kIntensity: {
        const float s = scale / 3.0f;
        for (int x = 0; x < w; ++x) {
          o[x] =
              (static_cast<float>(r[x]) + static_cast<float>(g[x]) + static_cast<float>(b[x])) * s;
        }
        break;
      }
      case SaliencyChannel::kRedGreen:
        for (int x = 0; x < w; ++x)
          o[x] = (static_cast<float>(r[x]) - static_cast<float>(g[x])) * scale;
        break;
      case SaliencyChannel::kBlueYellow:
        // For grey input b = g = r, and b - (r + g)/2 is exactly 0 in floating point.
        for (int x = 0; x < w; ++x) {
          o[x] = (static_cast<float>(b[x]) -
                  0.5f * (static_cast<float>(r[x]) + static_cast<float>(g[x]))) *
                 scale;
        }
        break;
    }
  }
}

}  // namespace

void opponent_plane(const std::array<cv::Mat, 3>& bgr, SaliencyChannel channel, cv::Mat& plane) {
  plane.create(bgr[0].size(), CV_32FC1);
  switch (bgr[0].depth()) {
    case CV_8U:
      opponent_rows<uint8_t>(bgr, channel, 1.0f / 255.0f, plane);
      break;
    case CV_16U:
      opponent_rows<uint16_t>(bgr, channel, 1.0f / 65535.0f, plane);
      break;
    case CV_32F:
      opponent_rows<float>(bgr, channel, 1.0f, plane);
      break;
    default:
      CV_Assert(false && "check_input() admits 8U, 16U and 32F only");
  }
}

int octave_count(cv::Size size, const SaliencyConfig& config) {
  // VOCUS2: the image can be halved floor(log2(min(w, h))) times.
  const auto min_side = static_cast<unsigned>(std::min(size.width, size.height));
  const int max_layer = static_cast<int>(std::bit_width(min_side)) - 1;
  const int last = std::min(max_layer, config.last_octave);
  return std::max(0, last - config.first_octave + 1);
}

double scale_sigma(double sigma, int s, int n) {
  return sigma * std::pow(2.0, static_cast<double>(s) / static_cast<double>(n));
}

double scale_step_sigma(const SaliencyConfig& config, int s) {
  const int n = config.scales_per_octave;
  const double now = scale_sigma(config.center_sigma_px, s, n);
  const double before = scale_sigma(config.center_sigma_px, s - 1, n);
  return std::sqrt(now * now - before * before);
}

double surround_sigma(const SaliencyConfig& config) {
  return std::sqrt(config.surround_sigma_px * config.surround_sigma_px -
                   config.center_sigma_px * config.center_sigma_px);
}

void half_size(const cv::Mat& src, cv::Mat& dst) {
  const cv::Size half(std::max(1, src.cols / 2), std::max(1, src.rows / 2));
  cv::resize(src, dst, half, 0.0, 0.0, cv::INTER_AREA);
}

void skip_octaves(const cv::Mat& plane, const SaliencyConfig& config, std::vector<cv::Mat>& scratch,
                  cv::Mat& out) {
  out = plane;
  if (config.first_octave == 0) return;
  const auto skipped = static_cast<std::size_t>(config.first_octave);
  scratch.resize(2 * skipped);  // [2o]: blurred, [2o + 1]: halved; reused across frames
  const double sigma = 2.0 * config.center_sigma_px;
  for (std::size_t o = 0; o < skipped; ++o) {
    cv::GaussianBlur(out, scratch[2 * o], cv::Size(), sigma, sigma, cv::BORDER_REPLICATE);
    half_size(scratch[2 * o], scratch[2 * o + 1]);
    out = scratch[2 * o + 1];
  }
}

void mean_of(const std::array<cv::Mat, kSaliencyChannels>& conspicuity, cv::Mat& mean) {
  mean.create(conspicuity[0].size(), CV_32FC1);
  for (int y = 0; y < mean.rows; ++y) {
    const float* a = conspicuity[0].ptr<float>(y);
    const float* b = conspicuity[1].ptr<float>(y);
    const float* c = conspicuity[2].ptr<float>(y);
    float* m = mean.ptr<float>(y);
    for (int x = 0; x < mean.cols; ++x)
      m[x] = (a[x] + b[x] + c[x]) * (1.0f / 3.0f);
  }
}

void finish(FinishBuffers& buffers, cv::Size input_size, const SaliencyConfig& config,
            cv::Mat& saliency_u8) {
  cv::Mat& mean = buffers.mean;
  double lo = 0.0, hi = 0.0;
  cv::minMaxLoc(mean, &lo, &hi);
  buffers.normalized.create(input_size, CV_32FC1);
  saliency_u8.create(input_size, CV_8UC1);
  if (!(hi - lo >= config.min_contrast) || hi - lo <= 0.0) {
    // Flat: nothing stands out (min-max would amplify rounding noise).
    buffers.normalized.setTo(0.0f);
    saliency_u8.setTo(0);
    return;
  }
  // The conspicuity floors on the normalised scale: k · median of the raw map, and the
  // absolute floor; the higher one applies.
  float floor_normalized = 0.0f;
  if (config.min_peak_over_median > 0.0) {
    std::vector<float>& v = buffers.scratch;
    v.clear();
    for (int y = 0; y < mean.rows; ++y)
      v.insert(v.end(), mean.ptr<float>(y), mean.ptr<float>(y) + mean.cols);
    const auto mid = v.begin() + static_cast<std::ptrdiff_t>(v.size() / 2);
    std::nth_element(v.begin(), mid, v.end());
    floor_normalized = static_cast<float>(
        (config.min_peak_over_median * static_cast<double>(*mid) - lo) / (hi - lo));
  }
  if (config.min_conspicuity > 0.0) {
    // Above the frame's peak, nothing is kept (a frame with nothing that stands out).
    floor_normalized = std::max(
        floor_normalized, config.min_conspicuity > hi
                              ? 2.0f
                              : static_cast<float>((config.min_conspicuity - lo) / (hi - lo)));
  }
  // Min-max normalisation to [0,1] (clamped against rounding), then the input size, then
  // 8 bits (in the same pass when no resize is needed).
  const bool same_size = mean.size() == input_size;
  cv::Mat& normalized = same_size ? buffers.normalized : mean;
  const auto flo = static_cast<float>(lo);
  const auto inv = static_cast<float>(1.0 / (hi - lo));
  for (int y = 0; y < mean.rows; ++y) {
    const float* m = mean.ptr<float>(y);
    float* n = normalized.ptr<float>(y);
    uint8_t* u = same_size ? saliency_u8.ptr<uint8_t>(y) : nullptr;
    for (int x = 0; x < mean.cols; ++x)
      n[x] = std::clamp((m[x] - flo) * inv, 0.0f, 1.0f);
    if (u != nullptr) {
      for (int x = 0; x < mean.cols; ++x)
        u[x] = cv::saturate_cast<uint8_t>(n[x] * 255.0f);
    }
  }
  if (!same_size) {
    cv::resize(mean, buffers.normalized, input_size, 0.0, 0.0, cv::INTER_LINEAR);
    for (int y = 0; y < input_size.height; ++y) {
      const float* n = buffers.normalized.ptr<float>(y);
      uint8_t* u = saliency_u8.ptr<uint8_t>(y);
      for (int x = 0; x < input_size.width; ++x)
        u[x] = cv::saturate_cast<uint8_t>(n[x] * 255.0f);
    }
  }

  // Released node: histogram equalisation, threshold-to-zero at 256 (1 - f).
  cv::equalizeHist(saliency_u8, saliency_u8);
  // Keep v > 256 (1 - f): with f = 0.05, v > 243.2, i.e. v >= 244.
  const int keep_from = static_cast<int>(std::floor(256.0 * (1.0 - config.keep_top_fraction))) + 1;
  const bool with_floor = floor_normalized > 0.0f;  // normalized >= 0: no floor otherwise
  for (int y = 0; y < saliency_u8.rows; ++y) {
    uint8_t* p = saliency_u8.ptr<uint8_t>(y);
    const float* n = buffers.normalized.ptr<float>(y);
    for (int x = 0; x < saliency_u8.cols; ++x) {
      if (p[x] < keep_from || (with_floor && n[x] < floor_normalized)) p[x] = 0;
    }
  }
}

}  // namespace saliency_detail
}  // namespace vsep
