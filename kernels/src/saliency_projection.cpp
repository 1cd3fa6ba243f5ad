#include "vsep/kernels/saliency_projection.hpp"

#include <tbb/blocked_range.h>
#include <tbb/enumerable_thread_specific.h>
#include <tbb/parallel_for.h>
#include <tsl/robin_map.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <vector>

namespace vsep {
namespace {

constexpr uint16_t kMaxObservations = std::numeric_limits<uint16_t>::max();
constexpr std::size_t kRowsPerTask = 4;

/// Integer sum and count of the pixel values that landed on one voxel: exact, so the merge
/// order of per-thread accumulators cannot change the result.
struct PixelSum {
  uint64_t sum = 0;
  uint32_t count = 0;
};

struct VoxelSum {
  VoxelKey key;
  PixelSum value;
};

class Accumulator {
 public:
  void add(const VoxelKey& k, uint8_t value) {
    // Neighbouring pixels mostly land on the same voxel: skip the hash lookup for runs.
    if (!(last_ != nullptr && last_key_ == k)) {
      last_ = &map_[k];
      last_key_ = k;
    }
    last_->sum += value;
    ++last_->count;
  }
  void append_to(std::vector<VoxelSum>& out) const {
    for (const auto& [k, v] : map_)
      out.push_back({k, v});
  }
  std::size_t rays_hit = 0;

 private:
  tsl::robin_map<VoxelKey, PixelSum, KeyHash> map_;
  VoxelKey last_key_{};
  // Points into map_: valid until the next insertion, which always refreshes it.
  PixelSum* last_ = nullptr;
};

/// Sliding-window minimum of `in` (rows x cols, row-major) over [-r, r] along one axis:
/// along each row (x) when `along_rows`, else along each column (y). O(n r).
void window_min(const std::vector<float>& in, std::vector<float>& out, std::size_t rows,
                std::size_t cols, int r, bool along_rows) {
  out.assign(in.size(), std::numeric_limits<float>::infinity());
  const auto ir = static_cast<std::ptrdiff_t>(r);
  const auto nr = static_cast<std::ptrdiff_t>(rows), nc = static_cast<std::ptrdiff_t>(cols);
  for (std::ptrdiff_t y = 0; y < nr; ++y)
    for (std::ptrdiff_t x = 0; x < nc; ++x) {
      float m = std::numeric_limits<float>::infinity();
      if (along_rows) {
        for (std::ptrdiff_t k = std::max<std::ptrdiff_t>(0, x - ir); k <= std::min(nc - 1, x + ir);
             ++k)
          m = std::min(m, in[static_cast<std::size_t>(y * nc + k)]);
      } else {
        for (std::ptrdiff_t k = std::max<std::ptrdiff_t>(0, y - ir); k <= std::min(nr - 1, y + ir);
             ++k)
          m = std::min(m, in[static_cast<std::size_t>(k * nc + x)]);
      }
      out[static_cast<std::size_t>(y * nc + x)] = m;
    }
}

}  // namespace

int spill_radius_samples(double spill_radius_px, double render_scale, int stride) {
  if (!(spill_radius_px > 0.0)) return 0;
  return std::max(1, static_cast<int>(std::lround(spill_radius_px * render_scale / stride)));
}

std::size_t reject_spill(const std::vector<std::optional<MapHit>>& hits,
                         std::vector<uint8_t>& values, std::size_t rows, std::size_t cols,
                         int radius, double depth_ratio, float tolerance_m, float salient_from) {
  const auto salient = [&](std::size_t i) { return values[i] >= salient_from && hits[i]; };
  // Distance of every salient sample that hit something; +inf elsewhere.
  std::vector<float> near(hits.size(), std::numeric_limits<float>::infinity());
  for (std::size_t i = 0; i < hits.size(); ++i)
    if (salient(i)) near[i] = hits[i]->distance_m;
  std::vector<float> tmp;
  window_min(near, tmp, rows, cols, radius, true);
  window_min(tmp, near, rows, cols, radius, false);  // near: the window's nearest salient hit
  std::size_t rejected = 0;
  const auto ratio = static_cast<float>(depth_ratio);
  // The median distance of the salient samples in the window: the surface the blob is on.
  const auto ir = static_cast<std::ptrdiff_t>(radius);
  const auto nr = static_cast<std::ptrdiff_t>(rows), nc = static_cast<std::ptrdiff_t>(cols);
  std::vector<uint8_t> keep(values.size(), 1);
  // Rows in parallel; each sample's verdict is written once, so the result does not depend
  // on the number of threads.
  tbb::parallel_for(tbb::blocked_range<std::ptrdiff_t>(0, nr), [&](const auto& range) {
    std::vector<float> window;
    for (std::ptrdiff_t y = range.begin(); y < range.end(); ++y)
      for (std::ptrdiff_t x = 0; x < nc; ++x) {
        const auto i = static_cast<std::size_t>(y * nc + x);
        if (!salient(i)) continue;
        const float d = hits[i]->distance_m;
        if (d > ratio * near[i] + tolerance_m) {
          keep[i] = 0;
          continue;
        }
        window.clear();
        for (std::ptrdiff_t yy = std::max<std::ptrdiff_t>(0, y - ir);
             yy <= std::min(nr - 1, y + ir); ++yy)
          for (std::ptrdiff_t xx = std::max<std::ptrdiff_t>(0, x - ir);
               xx <= std::min(nc - 1, x + ir); ++xx) {
            const auto j = static_cast<std::size_t>(yy * nc + xx);
            if (salient(j)) window.push_back(hits[j]->distance_m);
          }
        const auto mid = window.begin() + static_cast<std::ptrdiff_t>(window.size() / 2);
        std::nth_element(window.begin(), mid, window.end());
        const float m = *mid;
        if (d > ratio * m + tolerance_m || d < m / ratio - tolerance_m) keep[i] = 0;
      }
  });
  for (std::size_t i = 0; i < values.size(); ++i)
    if (salient(i) && keep[i] == 0) {
      values[i] = 0;
      ++rejected;
    }
  return rejected;
}

namespace {

ProjectionResult reject(ProjectionStatus s, std::string message) {
  ProjectionResult r;
  r.status = s;
  r.message = std::move(message);
  return r;
}

std::string check_config(const SaliencyMappingConfig& c) {
  auto in_255 = [](float v) { return std::isfinite(v) && v >= 0.0f && v <= 255.0f; };
  if (!(std::isfinite(c.gamma) && c.gamma >= 0.0f && c.gamma <= 1.0f))
    return "gamma must lie in [0, 1], got " + std::to_string(c.gamma);
  if (!in_255(c.s_thres)) return "s_thres must lie in [0, 255], got " + std::to_string(c.s_thres);
  if (!in_255(c.s_ior)) return "s_ior must lie in [0, 255], got " + std::to_string(c.s_ior);
  if (!(std::isfinite(c.beta) && c.beta >= 0.0))
    return "beta must be finite and >= 0, got " + std::to_string(c.beta);
  if (c.clock_unit != IorClockUnit::kSaliencyFrames && c.clock_unit != IorClockUnit::kSeconds)
    return "clock_unit has an unknown value";
  if (c.full_res_pixel_stride < 1)
    return "full_res_pixel_stride must be >= 1, got " + std::to_string(c.full_res_pixel_stride);
  if (!(std::isfinite(c.max_range_m) && c.max_range_m > 0.0))
    return "max_range_m must be finite and > 0, got " + std::to_string(c.max_range_m);
  if (!in_255(c.min_pixel_value))
    return "min_pixel_value must lie in [0, 255], got " + std::to_string(c.min_pixel_value);
  if (!(std::isfinite(c.spill_radius_px) && c.spill_radius_px >= 0.0))
    return "spill_radius_px must be finite and >= 0, got " + std::to_string(c.spill_radius_px);
  if (!(std::isfinite(c.spill_depth_ratio) && c.spill_depth_ratio >= 1.0))
    return "spill_depth_ratio must be finite and >= 1, got " + std::to_string(c.spill_depth_ratio);
  return {};
}

}  // namespace

void validate(const SaliencyMappingConfig& config) {
  if (const std::string e = check_config(config); !e.empty())
    throw std::invalid_argument("SaliencyMappingConfig: " + e);
}

int pixel_stride_for_scale(int full_res_pixel_stride, double render_scale) {
  return std::max(1, static_cast<int>(std::lround(full_res_pixel_stride * render_scale)));
}

const char* to_string(ProjectionStatus s) {
  switch (s) {
    case ProjectionStatus::kOk:
      return "ok";
    case ProjectionStatus::kInvalidConfig:
      return "invalid config";
    case ProjectionStatus::kInvalidPose:
      return "invalid pose";
    case ProjectionStatus::kInvalidIntrinsics:
      return "invalid intrinsics";
    case ProjectionStatus::kInvalidImage:
      return "invalid image";
    case ProjectionStatus::kInvalidClock:
      return "invalid clock";
  }
  return "?";
}

ProjectionResult project_saliency(VoxelGrid& grid, const MapScene& scene,
                                  const SaliencyObservation& obs,
                                  const SaliencyMappingConfig& config, float clock_now) {
  if (const std::string e = check_config(config); !e.empty())
    return reject(ProjectionStatus::kInvalidConfig, e);
  if (!is_finite(obs.T_W_C))
    return reject(ProjectionStatus::kInvalidPose, "T_W_C has non-finite entries");
  const PinholeIntrinsics& K = obs.K;
  if (!K.valid())
    return reject(ProjectionStatus::kInvalidIntrinsics,
                  "intrinsics must be finite with fx, fy > 0 and a positive size");
  if (!(std::isfinite(obs.render_scale) && obs.render_scale > 0.0))
    return reject(ProjectionStatus::kInvalidIntrinsics, "render_scale must be finite and > 0");
  const cv::Mat& img = obs.saliency;
  if (img.empty()) return reject(ProjectionStatus::kInvalidImage, "saliency image is empty");
  if (img.type() != CV_8UC1)
    return reject(ProjectionStatus::kInvalidImage,
                  "saliency image must be CV_8UC1, got type " + std::to_string(img.type()));
  if (img.cols != K.width || img.rows != K.height)
    return reject(ProjectionStatus::kInvalidImage,
                  "saliency image is " + std::to_string(img.cols) + "x" + std::to_string(img.rows) +
                      " but the intrinsics are for " + std::to_string(K.width) + "x" +
                      std::to_string(K.height));
  if (!std::isfinite(clock_now))
    return reject(ProjectionStatus::kInvalidClock, "clock value is not finite");

  const int stride = pixel_stride_for_scale(config.full_res_pixel_stride, obs.render_scale);
  const auto ustride = static_cast<std::size_t>(stride);
  const std::size_t rows = (static_cast<std::size_t>(img.rows) + ustride - 1) / ustride;
  const std::size_t cols = (static_cast<std::size_t>(img.cols) + ustride - 1) / ustride;
  const Eigen::Matrix3d R = obs.T_W_C.linear();
  const Vec3f origin = obs.T_W_C.translation().cast<float>();
  const auto t_max = static_cast<float>(config.max_range_m);

  // 1. Rays through the strided pixels, traced in parallel. Without the spill rule each
  // task adds its hits to the eq. (6) sums at once; with it the hits are kept per sample
  // (a sample without a ray has no hit), the rule runs over the whole frame, and a second
  // pass adds them.
  const bool spill = config.spill_radius_px > 0.0;
  const std::size_t samples = spill ? rows * cols : 0;
  std::vector<std::optional<MapHit>> hit_of(samples);
  std::vector<uint8_t> value_of(samples, 0);
  tbb::enumerable_thread_specific<Accumulator> local;
  tbb::enumerable_thread_specific<std::size_t> rays_traced(0);
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, rows, kRowsPerTask),
                    [&](const tbb::blocked_range<std::size_t>& range) {
                      std::vector<MapRay> rays;
                      std::vector<std::size_t> sample;
                      std::vector<uint8_t> values;
                      std::vector<std::optional<MapHit>> hits;
                      rays.reserve(range.size() * cols);
                      sample.reserve(range.size() * cols);
                      values.reserve(range.size() * cols);
                      for (std::size_t rr = range.begin(); rr < range.end(); ++rr) {
                        const int v = static_cast<int>(rr * ustride);
                        const uint8_t* row = img.ptr<uint8_t>(v);
                        for (std::size_t cc = 0; cc < cols; ++cc) {
                          const int u = static_cast<int>(cc * ustride);
                          if (row[u] < config.min_pixel_value) continue;
                          const Vec3d d = R * K.unproject(u, v);
                          rays.push_back({origin, d.normalized().cast<float>(), t_max});
                          sample.push_back(rr * cols + cc);
                          values.push_back(row[u]);
                        }
                      }
                      hits.resize(rays.size());
                      scene.first_hits(rays, hits);
                      rays_traced.local() += rays.size();
                      Accumulator& acc = local.local();
                      for (std::size_t j = 0; j < hits.size(); ++j) {
                        if (spill) {
                          hit_of[sample[j]] = hits[j];
                          value_of[sample[j]] = values[j];
                        } else if (hits[j]) {
                          ++acc.rays_hit;
                          acc.add(hits[j]->key, values[j]);
                        }
                      }
                    });
  ProjectionResult result;
  result.pixel_stride = stride;
  for (const std::size_t n_rays : rays_traced)
    result.rays += n_rays;

  // 1b. Background spill (config.spill_radius_px): salient samples off the surface their
  // window's blob is on get the value 0; then their eq. (6) sums.
  if (spill) {
    const int radius = spill_radius_samples(config.spill_radius_px, obs.render_scale, stride);
    result.samples_spill =
        reject_spill(hit_of, value_of, rows, cols, radius, config.spill_depth_ratio,
                     static_cast<float>(grid.resolution()), config.s_thres);
    tbb::parallel_for(tbb::blocked_range<std::size_t>(0, rows, kRowsPerTask),
                      [&](const tbb::blocked_range<std::size_t>& range) {
                        Accumulator& acc = local.local();
                        for (std::size_t i = range.begin() * cols; i < range.end() * cols; ++i) {
                          if (!hit_of[i]) continue;
                          ++acc.rays_hit;
                          acc.add(hit_of[i]->key, value_of[i]);
                        }
                      });
  }
  std::vector<VoxelSum> sums;
  for (const Accumulator& acc : local) {
    acc.append_to(sums);
    result.rays_hit += acc.rays_hit;
  }
  // 2. Merge in key order: the same voxel may have been hit from several threads.
  std::sort(sums.begin(), sums.end(),
            [](const VoxelSum& a, const VoxelSum& b) { return a.key < b.key; });
  std::size_t n = 0;
  for (std::size_t j = 0; j < sums.size(); ++j) {
    if (n > 0 && sums[n - 1].key == sums[j].key) {
      sums[n - 1].value.sum += sums[j].value.sum;
      sums[n - 1].value.count += sums[j].value.count;
    } else {
      sums[n++] = sums[j];
    }
  }
  sums.resize(n);

  // 3. eq. (6)-(7) and the labels, in ascending key order.
  const float lo_occ = grid.log_odds_occupied();
  for (const VoxelSum& s : sums) {
    const auto index = grid.block_index(block_of(s.key));
    const int i = local_index(s.key);
    if (!index) {
      ++result.voxels_not_occupied;
      continue;
    }
    VoxelBlock& b = grid.mutable_block(*index);
    const auto ui = static_cast<std::size_t>(i);
    if (!b.is_known(i) || b.log_odds[ui] < lo_occ) {
      ++result.voxels_not_occupied;
      continue;
    }
    const float s_proj =
        static_cast<float>(static_cast<double>(s.value.sum) / s.value.count);  // eq. (6)
    const SaliencyState before = b.saliency_state[ui];
    if (config.sticky_salient && before == SaliencyState::kSalient) {
      if (b.observations[ui] < kMaxObservations) ++b.observations[ui];
      ++result.voxels_observed;
      continue;
    }
    const bool first = before == SaliencyState::kNone;
    const float s_m =
        first ? s_proj : b.saliency[ui] + config.gamma * (s_proj - b.saliency[ui]);  // eq. (7)
    SaliencyState after = SaliencyState::kInhibited;                                 // final
    if (before != SaliencyState::kInhibited)
      after = s_m >= config.s_thres ? SaliencyState::kSalient : SaliencyState::kNormal;
    float since = first ? std::numeric_limits<float>::quiet_NaN() : b.salient_since[ui];
    if (after == SaliencyState::kSalient && std::isnan(since)) {
      since = clock_now;
      ++result.voxels_became_salient;
    }
    grid.set_saliency(*index, i, s_m, after, since);
    if (b.observations[ui] < kMaxObservations) ++b.observations[ui];
    ++result.voxels_observed;
    result.voxels_first_seen += first ? 1 : 0;
  }
  return result;
}

}  // namespace vsep
