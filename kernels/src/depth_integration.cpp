#include "vsep/kernels/depth_integration.hpp"

#include <tbb/blocked_range.h>
#include <tbb/enumerable_thread_specific.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <array>
#include <deque>
#include <limits>

#include "vsep/kernels/dda.hpp"

namespace vsep {
namespace {

constexpr uint8_t kMarkFree = 1;
constexpr uint8_t kMarkOccupied = 2;

/// Voxel marks of one scan, in sparse 8^3 blocks (one byte per voxel). Blocks live in a
/// deque so that the pointer a ray walk holds stays valid while new blocks are added.
class MarkSet {
 public:
  using Marks = std::array<uint8_t, kBlockVoxels>;

  [[nodiscard]] uint8_t* block(const BlockKey& b) {
    const auto [it, inserted] = index_.try_emplace(b, static_cast<uint32_t>(keys_.size()));
    if (inserted) {
      keys_.push_back(b);
      marks_.emplace_back().fill(0);
    }
    return marks_[it->second].data();
  }

  void merge_into(MarkSet& out) const {
    for (std::size_t j = 0; j < keys_.size(); ++j) {
      uint8_t* dst = out.block(keys_[j]);
      for (std::size_t i = 0; i < kBlockVoxels; ++i) dst[i] |= marks_[j][i];
    }
  }

  [[nodiscard]] std::size_t size() const { return keys_.size(); }
  [[nodiscard]] const BlockKey& key(std::size_t j) const { return keys_[j]; }
  [[nodiscard]] const Marks& marks(std::size_t j) const { return marks_[j]; }

  std::size_t rays = 0, skipped = 0, clipped_range = 0, clipped_extent = 0;

 private:
  tsl::robin_map<BlockKey, uint32_t, KeyHash> index_;
  std::vector<BlockKey> keys_;
  std::deque<Marks> marks_;
};

/// The DDA of traverse() (same walk, so the same voxels), marking into the block-local
/// arrays directly: the block is looked up only when the walk crosses a block face.
void walk_and_mark(const Vec3d& a, const Vec3d& b, double inv_r, uint8_t end_mark, MarkSet& marks) {
  constexpr int kStride[3] = {1, kBlockSide, kBlockSide * kBlockSide};
  detail::DdaWalk w(a, b, inv_r);
  BlockKey bk = block_of(w.current());
  uint8_t* blk = marks.block(bk);
  int local[3] = {w.key[0] & kBlockMask, w.key[1] & kBlockMask, w.key[2] & kBlockMask};
  int li = local_index(w.current());
  while (w.remaining > 0) {
    blk[li] |= kMarkFree;  // not the end voxel: the ray passes through it
    const int ax = w.advance();
    local[ax] += w.step[ax];
    if (static_cast<unsigned>(local[ax]) > static_cast<unsigned>(kBlockMask)) {
      local[ax] &= kBlockMask;
      (&bk.x)[ax] += w.step[ax];
      blk = marks.block(bk);
      li = local[0] | (local[1] << kBlockShift) | (local[2] << (2 * kBlockShift));
    } else {
      li += w.step[ax] * kStride[ax];
    }
  }
  blk[li] |= end_mark;
}

/// Segment [o, o + t d], t in [t0, t1], clipped to a box (slab method).
bool clip_to_box(const Vec3d& o, const Vec3d& d, const Vec3d& lo, const Vec3d& hi, double& t0, double& t1) {
  for (int a = 0; a < 3; ++a) {
    if (d[a] == 0.0) {
      if (o[a] < lo[a] || o[a] > hi[a]) return false;
      continue;
    }
    const double inv = 1.0 / d[a];
    double ta = (lo[a] - o[a]) * inv, tb = (hi[a] - o[a]) * inv;
    if (ta > tb) std::swap(ta, tb);
    t0 = std::max(t0, ta);
    t1 = std::min(t1, tb);
    if (t0 > t1) return false;
  }
  return true;
}

/// Scan geometry shared by all rays of one integration call.
struct RayContext {
  Vec3d origin;
  double inv_r;
  double max_range;
  double min_range;
  Vec3d box_lo, box_hi;  // the extent, shrunk by a hair so clipped points stay inside
};

void trace(const RayContext& c, const Vec3d& endpoint, MarkSet& marks) {
  if (!endpoint.allFinite()) {
    ++marks.skipped;
    return;
  }
  Vec3d d = endpoint - c.origin;
  if (!d.allFinite()) {  // finite endpoint so far away that the difference overflows
    ++marks.skipped;
    return;
  }
  double len = d.norm();
  if (!std::isfinite(len)) len = d.stableNorm();  // |d|^2 overflowed; |d| did not
  // A zero-length ray has no direction: it is no measurement (OctoMap would mark the
  // sensor's own voxel occupied).
  if (len == 0.0 || len < c.min_range) {
    ++marks.skipped;
    return;
  }
  ++marks.rays;
  const bool range_cut = len > c.max_range;
  if (range_cut) {
    d *= c.max_range / len;
    ++marks.clipped_range;
  }
  double t0 = 0.0, t1 = 1.0;
  if (!clip_to_box(c.origin, d, c.box_lo, c.box_hi, t0, t1)) {
    ++marks.clipped_extent;
    return;
  }
  const bool end_cut = t1 < 1.0;
  if (end_cut || t0 > 0.0) ++marks.clipped_extent;
  const Vec3d a = c.origin + t0 * d;
  const Vec3d b = c.origin + t1 * d;
  // The end voxel: occupied for a measured endpoint; excluded for a range cut (OctoMap);
  // free when the ray leaves the extent there (it passes through it).
  const uint8_t end_mark = end_cut ? kMarkFree : (range_cut ? uint8_t{0} : kMarkOccupied);
  walk_and_mark(a, b, c.inv_r, end_mark, marks);
}

IntegrationResult reject(IntegrationStatus s, std::string message) {
  IntegrationResult r;
  r.status = s;
  r.message = std::move(message);
  return r;
}

template <class TraceRows>
IntegrationResult integrate(VoxelGrid& grid, std::size_t rows, TraceRows&& trace_rows) {
  tbb::enumerable_thread_specific<MarkSet> local;
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, rows, 8), [&](const tbb::blocked_range<std::size_t>& range) {
    trace_rows(range.begin(), range.end(), local.local());
  });

  IntegrationResult result;
  MarkSet merged;
  for (const MarkSet& m : local) {
    m.merge_into(merged);
    result.rays += m.rays;
    result.rays_skipped += m.skipped;
    result.rays_clipped_range += m.clipped_range;
    result.rays_clipped_extent += m.clipped_extent;
  }

  std::vector<uint32_t> order(merged.size());
  for (std::size_t j = 0; j < order.size(); ++j) order[j] = static_cast<uint32_t>(j);
  std::sort(order.begin(), order.end(), [&](uint32_t a, uint32_t b) { return merged.key(a) < merged.key(b); });

  std::size_t new_blocks = 0;
  for (const uint32_t j : order) new_blocks += grid.find_block(merged.key(j)) == nullptr ? 1 : 0;
  if (grid.would_exceed_memory(new_blocks))
    return reject(IntegrationStatus::kMemoryCapExceeded,
                  "scan needs " + std::to_string(new_blocks) + " new blocks, which would exceed max_memory_bytes = " +
                      std::to_string(grid.config().max_memory_bytes));

  const std::size_t blocks_before = grid.num_blocks();
  for (const uint32_t j : order) {
    const auto& marks = merged.marks(j);
    const uint32_t index = grid.get_or_allocate(merged.key(j));
    bool changed = false;
    for (int i = 0; i < kBlockVoxels; ++i) {
      const uint8_t m = marks[static_cast<std::size_t>(i)];
      if (m == 0) continue;
      const bool hit = (m & kMarkOccupied) != 0;  // occupied wins over free
      changed |= grid.update_occupancy(index, i, hit);
      ++(hit ? result.voxels_hit : result.voxels_miss);
    }
    if (changed) result.blocks_changed.push_back(index);
  }
  result.blocks_allocated = grid.num_blocks() - blocks_before;
  std::sort(result.blocks_changed.begin(), result.blocks_changed.end());
  return result;
}

/// Rotation orthonormal with det +1, last row (0 0 0 1): a scaled or sheared pose would
/// silently distort every ray.
bool is_rigid(const Pose& T) {
  constexpr double kTolerance = 1e-6;
  const Eigen::Matrix3d R = T.linear();
  return (R.transpose() * R - Eigen::Matrix3d::Identity()).cwiseAbs().maxCoeff() < kTolerance &&
         R.determinant() > 0.0 && T.matrix().row(3).isApprox(Eigen::RowVector4d(0, 0, 0, 1));
}

std::string check_config(const IntegrationConfig& c) {
  if (!std::isfinite(c.max_range_m) || c.max_range_m <= 0.0) return "max_range_m must be finite and > 0";
  if (!std::isfinite(c.min_range_m) || c.min_range_m < 0.0 || c.min_range_m >= c.max_range_m)
    return "min_range_m must be finite, >= 0 and < max_range_m";
  if (c.pixel_stride < 1) return "pixel_stride must be >= 1";
  return {};
}

RayContext make_context(const VoxelGrid& grid, const Vec3d& origin, const IntegrationConfig& config) {
  const double r = grid.resolution();
  const double hair = 1e-6 * r;
  const VoxelKey lo = grid.extent_min_key(), hi = grid.extent_max_key();
  return RayContext{origin,
                    grid.inv_resolution(),
                    config.max_range_m,
                    config.min_range_m,
                    Vec3d(lo.x * r + hair, lo.y * r + hair, lo.z * r + hair),
                    Vec3d((hi.x + 1) * r - hair, (hi.y + 1) * r - hair, (hi.z + 1) * r - hair)};
}

}  // namespace

const char* to_string(IntegrationStatus s) {
  switch (s) {
    case IntegrationStatus::kOk: return "ok";
    case IntegrationStatus::kInvalidPose: return "invalid pose";
    case IntegrationStatus::kInvalidIntrinsics: return "invalid intrinsics";
    case IntegrationStatus::kInvalidImage: return "invalid image";
    case IntegrationStatus::kInvalidConfig: return "invalid config";
    case IntegrationStatus::kMemoryCapExceeded: return "memory cap exceeded";
  }
  return "?";
}

IntegrationResult integrate_depth(VoxelGrid& grid, const cv::Mat& depth_m, const PinholeIntrinsics& K,
                                  const Pose& T_W_C, const IntegrationConfig& config) {
  if (const std::string e = check_config(config); !e.empty()) return reject(IntegrationStatus::kInvalidConfig, e);
  if (!is_finite(T_W_C)) return reject(IntegrationStatus::kInvalidPose, "T_W_C has non-finite entries");
  if (!is_rigid(T_W_C))
    return reject(IntegrationStatus::kInvalidPose, "T_W_C is not a rigid transform (rotation not orthonormal)");
  if (!K.valid())
    return reject(IntegrationStatus::kInvalidIntrinsics, "intrinsics must be finite with fx, fy > 0 and a positive size");
  if (depth_m.empty()) return reject(IntegrationStatus::kInvalidImage, "depth image is empty");
  if (depth_m.type() != CV_32FC1)
    return reject(IntegrationStatus::kInvalidImage, "depth image must be CV_32FC1 metres, got type " +
                                                        std::to_string(depth_m.type()));
  if (depth_m.cols != K.width || depth_m.rows != K.height)
    return reject(IntegrationStatus::kInvalidImage,
                  "depth image is " + std::to_string(depth_m.cols) + "x" + std::to_string(depth_m.rows) +
                      " but the intrinsics are for " + std::to_string(K.width) + "x" + std::to_string(K.height));

  const RayContext ctx = make_context(grid, T_W_C.translation(), config);
  const Eigen::Matrix3d R = T_W_C.linear();
  const auto stride = static_cast<std::size_t>(config.pixel_stride);
  const std::size_t rows = (static_cast<std::size_t>(depth_m.rows) + stride - 1) / stride;
  return integrate(grid, rows, [&](std::size_t r0, std::size_t r1, MarkSet& marks) {
    for (std::size_t rr = r0; rr < r1; ++rr) {
      const int v = static_cast<int>(rr * stride);
      const float* row = depth_m.ptr<float>(v);
      for (int u = 0; u < depth_m.cols; u += config.pixel_stride) {
        const double z = row[u];
        if (!std::isfinite(z) || z <= 0.0) {
          ++marks.skipped;
          continue;
        }
        const Vec3d p_C = K.unproject(u, v) * z;
        trace(ctx, ctx.origin + R * p_C, marks);
      }
    }
  });
}

IntegrationResult integrate_points(VoxelGrid& grid, std::span<const Vec3d> points_W, const Vec3d& origin_W,
                                   const IntegrationConfig& config) {
  if (const std::string e = check_config(config); !e.empty()) return reject(IntegrationStatus::kInvalidConfig, e);
  if (!origin_W.allFinite()) return reject(IntegrationStatus::kInvalidPose, "sensor origin is not finite");
  const RayContext ctx = make_context(grid, origin_W, config);
  constexpr std::size_t kChunk = 256;
  const std::size_t rows = (points_W.size() + kChunk - 1) / kChunk;
  return integrate(grid, rows, [&](std::size_t r0, std::size_t r1, MarkSet& marks) {
    const std::size_t end = std::min(points_W.size(), r1 * kChunk);
    for (std::size_t i = r0 * kChunk; i < end; ++i) trace(ctx, points_W[i], marks);
  });
}

}  // namespace vsep
