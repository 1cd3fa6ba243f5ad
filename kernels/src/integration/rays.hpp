#pragma once
// Internal to depth integration (kernels/src/integration/): the scan geometry shared by both
// kernels (the dense scan and the per-ray slab walks) and a ray's range cut and extent clip.
// prepare() runs once per ray inside the kernels' loops: like the other helpers below it sits
// in an anonymous namespace, so that every kernel's translation unit has its own copy and
// inlines it as it did when the kernels were one file (the build has no LTO).

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <opencv2/core/mat.hpp>
#include <optional>
#include <span>
#include <string>
#include <utility>

#include "vsep/kernels/depth_integration.hpp"
#include "vsep/kernels/detail/int_floor.hpp"

namespace vsep::integration {

constexpr uint8_t kMarkFree = 1;
constexpr uint8_t kMarkOccupied = 2;

/// Per-ray outcome counters of one thread.
struct RayCounts {
  std::size_t rays = 0, skipped = 0, clipped_range = 0, clipped_extent = 0;
  void add_to(IntegrationResult& r) const {
    r.rays += rays;
    r.rays_skipped += skipped;
    r.rays_clipped_range += clipped_range;
    r.rays_clipped_extent += clipped_extent;
  }
};

/// Scan geometry shared by all rays of one integration call.
struct RayContext {
  Vec3d origin;
  double inv_r;
  double max_range;
  double min_range;
  Vec3d box_lo, box_hi;  // the extent, shrunk by a hair so clipped points stay inside
  bool origin_inside;    // origin inside [box_lo, box_hi]: rays start at the origin
};

/// A measured ray after range cut and extent clipping, in voxel units.
struct Segment {
  Vec3d a, b;
  uint8_t end_mark = 0;
};

constexpr int kTileLevels = 4;
constexpr int kTile = 1 << kTileLevels;  // 16 x 16 lattice pixels per root node

struct DepthScan {
  const cv::Mat& depth;
  const PinholeIntrinsics& K;
  Eigen::Matrix3d R;
  int stride;
  int lattice_w, lattice_h;  // pixels integrated per row and column
  RayContext ctx;
  Vec3d s;  // the camera in voxel units

  /// Ray direction of lattice pixel (iu, iv) in the world (voxel units and metres alike).
  [[nodiscard]] Vec3d direction(int iu, int iv) const {
    return R * K.unproject(iu * stride, iv * stride);
  }
};

namespace {

using detail::floor_to_int;  // std::floor without a libm call, for |x| < 2^31

/// Segment [o, o + t d], t in [t0, t1], clipped to a box (slab method).
[[maybe_unused]] bool clip_to_box(const Vec3d& o, const Vec3d& d, const Vec3d& lo, const Vec3d& hi,
                                  double& t0, double& t1) {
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

/// Range cut and extent clip of the ray origin -> endpoint; false when it stores nothing.
[[maybe_unused]] bool prepare(const RayContext& c, const Vec3d& endpoint, RayCounts& marks,
                              Segment& seg) {
  if (!endpoint.allFinite()) {
    ++marks.skipped;
    return false;
  }
  Vec3d d = endpoint - c.origin;
  if (!d.allFinite()) {  // finite endpoint so far away that the difference overflows
    ++marks.skipped;
    return false;
  }
  double len = d.norm();
  if (!std::isfinite(len)) len = d.stableNorm();  // |d|^2 overflowed; |d| did not
  // A zero-length ray has no direction: it is no measurement (OctoMap would mark the
  // sensor's own voxel occupied).
  if (len == 0.0 || len < c.min_range) {
    ++marks.skipped;
    return false;
  }
  ++marks.rays;
  const bool range_cut = len > c.max_range;
  if (range_cut) {
    d *= c.max_range / len;
    ++marks.clipped_range;
  }
  double t0 = 0.0, t1 = 1.0;
  const Vec3d end = c.origin + d;
  const bool inside = c.origin_inside && (end.array() >= c.box_lo.array()).all() &&
                      (end.array() <= c.box_hi.array()).all();
  if (!inside && !clip_to_box(c.origin, d, c.box_lo, c.box_hi, t0, t1)) {
    ++marks.clipped_extent;
    return false;
  }
  const bool end_cut = t1 < 1.0;
  if (end_cut || t0 > 0.0) ++marks.clipped_extent;
  seg.a = (t0 > 0.0 ? Vec3d(c.origin + t0 * d) : c.origin) * c.inv_r;
  seg.b = (end_cut ? Vec3d(c.origin + t1 * d) : end) * c.inv_r;
  // The end voxel: occupied for a measured endpoint; excluded for a range cut (OctoMap);
  // free when the ray leaves the extent there (it passes through it).
  seg.end_mark = end_cut ? kMarkFree : (range_cut ? uint8_t{0} : kMarkOccupied);
  return true;
}

[[maybe_unused]] IntegrationResult reject(IntegrationStatus s, std::string message) {
  IntegrationResult r;
  r.status = s;
  r.message = std::move(message);
  return r;
}

}  // namespace

/// The dense path for a depth image (dense_scan.cpp), or nothing when it does not apply (the
/// camera outside the extent, or a range box larger than its cap).
[[nodiscard]] std::optional<IntegrationResult> integrate_dense(VoxelGrid& grid,
                                                               const DepthScan& scan);
/// A depth image by per-ray slab walks, 16 x 16 pixel tiles sharing their walk near the
/// camera (slab_walk.cpp).
[[nodiscard]] IntegrationResult integrate_tiles(VoxelGrid& grid, const DepthScan& scan);
/// A point cloud by per-ray slab walks (slab_walk.cpp).
[[nodiscard]] IntegrationResult integrate_rays(VoxelGrid& grid, const RayContext& ctx,
                                               std::span<const Vec3d> points_W);

}  // namespace vsep::integration
