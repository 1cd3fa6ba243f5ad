// Alternative exploration kernel, kept as the ray-set design and as a second,
// independent implementation; the default is the shadow scan (shadow_scan.cpp). Selected by
// GainConfig::exploration_kernel = ExplorationKernel::kRays.
//
// A fixed ray set (ray_set.hpp, every voxel centre in the frustum is entered by a ray) marched
// with the DDA through the grid and cut at the first occupied voxel. Each voxel is decided once
// per viewpoint (a per-thread stamped visited set). A ray counts the voxels it enters until it
// has passed through the 3x3x3 neighbourhood of an occupied voxel: up to there, provably, each
// voxel's own line of sight is clear too (the argument is in phase 2 below). The voxels entered
// only by rays that had passed such a neighbourhood are decided by their own line of sight, the
// definition itself. So the kernel never counts a voxel the definition does not (up to the
// rounding of exact edge crossings); it misses a voxel whose clear line of sight no unblocked
// ray follows (a gap narrower than the ray spacing). Near the camera, where tens of rays cross
// every voxel, the kernel first enumerates the voxels within 1 m: when no occupied voxel lies
// there, it counts the eligible ones directly and starts the rays just inside the edge of that
// clear ball. On the fixed maps the counts equal the reference's at 186-191 of 200 viewpoints,
// the worst relative error of a gain is 0.57 % and the mean at most 0.05 %. It is 3-4x slower
// than the shadow scan (bench/README.md, "Gain kernels: history moved from the headers").
//
// Occlusion source. A ray is cut by the DDA itself when it enters an occupied voxel. An Embree
// scene of the occupied voxels could only shorten the marches, not replace them: the march must
// read every cell up to the cut anyway, for its class and its near-occupied flag, so Embree
// would have to beat the occupancy bit the DDA already reads.

#include <cassert>
#include <cmath>
#include <cstdint>
#include <limits>
#include <utility>
#include <vector>

#include "evaluator_impl.hpp"
#include "line_of_sight.hpp"

namespace vsep {
namespace {

/// Radius of the near field the exploration kernel classifies directly instead of marching
/// every ray through it (see GainEvaluator::Impl::exploration).
constexpr double kNearFieldM = 1.0;  // 1.0 and 1.5 m measured within 1 % (callgrind)

/// Parameter where the ray o + t d (t >= 0) leaves the box, or -1 when it misses it;
/// inv_d = 1 / d per axis (±inf where d is 0).
double exit_parameter(const Vec3d& o, const Vec3d& d, const Vec3d& inv_d, const Vec3d& lo,
                      const Vec3d& hi) {
  double t_in = 0.0, t_out = std::numeric_limits<double>::infinity();
  for (int a = 0; a < 3; ++a) {
    if (d[a] == 0.0) {
      if (o[a] < lo[a] || o[a] > hi[a]) return -1.0;
      continue;
    }
    const double inv = inv_d[a];
    double ta = (lo[a] - o[a]) * inv, tb = (hi[a] - o[a]) * inv;
    if (ta > tb) std::swap(ta, tb);
    t_in = std::max(t_in, ta);
    t_out = std::min(t_out, tb);
  }
  return t_in <= t_out ? t_out : -1.0;
}

}  // namespace

template <class Classes>
ExplorationCounts GainEvaluator::Impl::exploration(const VoxelGrid& grid, Classes& classes,
                                                   const State4& xi, GainScratch& s) const {
  ExplorationCounts counts;
  if (sees_nothing(grid, xi)) return counts;
  const Frustum frustum(config.camera, R_B_C, xi);
  const Vec3d& o = xi.position;
  const double r = grid.resolution();
  const double length = rays.length_m();

  // Phase 1: world directions and march lengths. Rays end at d_max or where they leave the
  // box of V^E voxels (nothing beyond can count; a ray cannot re-enter a box). A MapScene
  // would cut t_end_m at the first occupied voxel here (see the header).
  const VoxelKey bmin = grid.bounds_min_key(), bmax = grid.bounds_max_key();
  const Vec3d lo(bmin.x * r, bmin.y * r, bmin.z * r);
  const Vec3d hi((bmax.x + 1) * r, (bmax.y + 1) * r, (bmax.z + 1) * r);
  const double cos_yaw = std::cos(xi.yaw_rad), sin_yaw = std::sin(xi.yaw_rad);
  const std::vector<Vec3d>& dir_B = rays.directions_B();
  for (std::size_t i = 0; i < dir_B.size(); ++i) {
    const Vec3d& b = dir_B[i];
    const Vec3d u(cos_yaw * b.x() - sin_yaw * b.y(), sin_yaw * b.x() + cos_yaw * b.y(), b.z());
    s.dir_W[i] = u;
    s.inv_dir[i] = Vec3d(1.0 / u.x(), 1.0 / u.y(), 1.0 / u.z());
    const double t_exit = exit_parameter(o, u, s.inv_dir[i], lo, hi);
    s.t_end_m[i] = t_exit <= 0.0 ? 0.0 : std::min(length, t_exit);
  }

  // Phase 2: march, classify each voxel on its first visit, stop at the first occupied one.
  // Which voxels a ray may count: an occupied voxel is flagged together with its 3x3x3
  // neighbourhood ("near", kNearOccupied), and a ray becomes "suspect" once it has left a
  // flagged voxel. A ray that is not suspect counts every voxel it enters, and that count is
  // the line-of-sight definition's: suppose the ray enters v at the point e (|e - c| <=
  // √3 r / 2, c the centre of v; the camera at the origin) while an occupied o != v blocks the
  // centre line at p = λ c, λ < 1. The ray's point λ e lies before e, so outside v, and within
  // λ |e - c| < r of p, so in a voxel of o's neighbourhood, which the ray left before it
  // entered v (or it was stopped at o itself): the ray was suspect. The voxels entered only by
  // suspect rays are decided after the marches by the centre line itself
  // (line_of_sight_clear, the reference's test). What remains approximate: a voxel whose
  // centre line is clear but that no unblocked ray enters (a line of sight through a gap
  // narrower than the ray spacing) is missed. In an empty map every voxel centre in the
  // frustum is entered (ray_set.hpp), so none is missed.
  s.next_epoch();
  s.visited.clear();
  constexpr uint32_t kEpochShift = 24, kDone = 1u << 23, kClassShift = 21, kNear = 1u << 20;
  const uint32_t epoch_bits = s.epoch << kEpochShift;
  // Fast path test: visited in this call, done, class unknown or free (bit 22 clear), and
  // while the ray is not suspect, not near-occupied.
  constexpr uint32_t kFastMask = 0xFFu << kEpochShift | kDone | (2u << kClassShift);
  const uint32_t fast_value = epoch_bits | kDone;
  const double inv_r = grid.inv_resolution();
  const VoxelKey k0 = grid.key_of(o);
  const int32_t bx = k0.x - half, by = k0.y - half, bz = k0.z - half;
  const int64_t stride[3] = {1, side, static_cast<int64_t>(side) * side};
  const int64_t idx0 = (static_cast<int64_t>(k0.z - bz) * side + (k0.y - by)) * side + (k0.x - bx);
  uint32_t* const stamps = s.stamps.data();
  uint32_t n[3] = {0, 0, 0};

  // Phase 2a: the clear near field. Near the camera every voxel is crossed by many rays (at
  // 0.5 m a voxel by ~100 of them), most of the march. If no occupied voxel lies within
  // distance t_clear of the camera anywhere a ray can pass, (i) every eligible voxel with
  // centre distance |c| <= t_clear has a clear line of sight (it lies in a ball no occupied
  // voxel touches) and is counted here directly; (ii) every other voxel is entered by any
  // ray through it at a parameter > |c| - √3 r / 2 > t_clear - r, so no entry is lost; and
  // (iii) the point λ e of phase 2's argument lies at a ray parameter > t_clear - √3 r / 2
  // (every occupied point is beyond t_clear), so no flag is lost either (the near-field
  // stamps keep theirs). So the rays may start at t_start = t_clear - r: what is counted is
  // still exactly {voxels some ray reaches} ∩ {clear line of sight}, plus the near field (the
  // suspect logic only decides which of them need the walk), up to the rounding of exact edge
  // crossings. Rays leave the FoV pyramid by less than 2R (outermost rows), hence the
  // clearance test inflates each voxel by `margin`. Voxels are enumerated in the box of the
  // near pyramid; the nearest occupied centre bounds t_clear.
  double t_start = 0.0;
  {
    const double near_m = std::min(kNearFieldM, length);
    const double half_diag = 0.5 * std::sqrt(3.0) * r;
    const double margin = half_diag + near_m * std::sin(2.0 * rays.covering_radius_rad());
    CameraModel near_camera = config.camera;
    near_camera.max_range_m = near_m;
    const Aabb box = Frustum(near_camera, R_B_C, xi).bounding_box().expanded(margin);
    const VoxelKey klo = grid.key_of(box.min), khi = grid.key_of(box.max);
    const int32_t x0 = std::max(klo.x, k0.x - half + 1), x1 = std::min(khi.x, k0.x + half - 1);
    const int32_t y0 = std::max(klo.y, k0.y - half + 1), y1 = std::min(khi.y, k0.y + half - 1);
    const int32_t z0 = std::max(klo.z, k0.z - half + 1), z1 = std::min(khi.z, k0.z + half - 1);
    double occ_sq = (near_m + margin) * (near_m + margin);  // nearest occupied centre so far
    s.near.clear();
    for (int32_t z = z0; z <= z1; ++z) {
      const double dz = (z + 0.5) * r - o.z();
      for (int32_t y = y0; y <= y1; ++y) {
        const double dy = (y + 0.5) * r - o.y();
        const double dzy_sq = dz * dz + dy * dy;
        if (dzy_sq >= occ_sq) continue;
        int64_t idx = (static_cast<int64_t>(z - bz) * side + (y - by)) * side + (x0 - bx);
        for (int32_t x = x0; x <= x1; ++x, ++idx) {
          const double dx = (x + 0.5) * r - o.x();
          const double d_sq = dzy_sq + dx * dx;
          // Farther than the nearest occupied centre: cannot lower it, and cannot be counted
          // here (t_clear < that distance).
          if (d_sq >= occ_sq) continue;
          const VoxelKey k{x, y, z};
          const Vec3d c = grid.center_of(k);  // as the march computes it
          if (!frustum.may_intersect_ball(c, margin)) continue;
          const uint32_t flags = classes.classify(k);
          if ((flags & 3u) == kOccupied) {
            occ_sq = d_sq;
          } else if (key_in(k, bmin, bmax) && frustum.contains(c)) {
            s.near.push_back({idx, d_sq, flags});
          }
        }
      }
    }
    const double t_clear = std::min(near_m, std::sqrt(occ_sq) - half_diag);
    if (t_clear > 2.0 * r && !check_every_count) {  // below, the march is cheap anyway
      const double t_clear_sq = t_clear * t_clear;
      for (const GainScratch::NearVoxel& v : s.near) {
        if (v.dist_sq_m2 > t_clear_sq) continue;
        const uint32_t cls = v.flags & 3u;
        ++n[cls];
        // The flag is kept: a ray passing this voxel near an occupied one becomes suspect.
        stamps[v.idx] =
            epoch_bits | kDone | cls << kClassShift | ((v.flags & kNearOccupied) != 0 ? kNear : 0u);
      }
      t_start = t_clear - r;
    }
  }

  for (std::size_t i = 0; i < dir_B.size(); ++i) {
    const double t_end = s.t_end_m[i];
    if (t_end <= t_start) continue;
    const Vec3d& u = s.dir_W[i];
    // Amanatides-Woo from the viewpoint's voxel; plain scalars keep the walk in registers.
    double tx, ty, tz, dx, dy, dz;
    int32_t sx, sy, sz;
    int64_t ix, iy, iz;
    const Vec3d& inv_u = s.inv_dir[i];
    // From the camera's voxel, or from the voxel of o + t_start u past the clear near field.
    const VoxelKey ks = t_start > 0.0 ? grid.key_of(o + t_start * u) : k0;
    dda_axis(u.x(), inv_u.x(), o.x(), ks.x, r, stride[0], tx, dx, sx, ix);
    dda_axis(u.y(), inv_u.y(), o.y(), ks.y, r, stride[1], ty, dy, sy, iy);
    dda_axis(u.z(), inv_u.z(), o.z(), ks.z, r, stride[2], tz, dz, sz, iz);
    int32_t kx = ks.x, ky = ks.y, kz = ks.z;
    int64_t idx =
        idx0 + (ks.x - k0.x) * stride[0] + (ks.y - k0.y) * stride[1] + (ks.z - k0.z) * stride[2];
    // Until the ray is suspect, flagged voxels take the slow path (to make it suspect).
    bool suspect = check_every_count;
    uint32_t fast_mask = suspect ? kFastMask : kFastMask | kNear;
    for (;;) {
      assert(idx >= 0 && static_cast<std::size_t>(idx) < s.stamps.size());
      uint32_t stamp = stamps[idx];
      if ((stamp & fast_mask) != fast_value) {
        if ((stamp & (0xFFu << kEpochShift)) != epoch_bits) {  // first visit in this call
          const VoxelKey k{kx, ky, kz};
          const uint32_t flags = classes.classify(k);
          const Vec3d c = grid.center_of(k);
          const bool eligible = key_in(k, bmin, bmax) && frustum.contains(c);
          stamp = epoch_bits | (flags & 3u) << kClassShift |
                  ((flags & kNearOccupied) != 0 ? kNear : 0u) | (eligible ? 0u : kDone);
          if (eligible) s.visited.push_back({idx, k});
        }
        const uint32_t cls = stamp >> kClassShift & 3u;
        if ((stamp & kDone) == 0 && !suspect) {
          ++n[cls];
          stamp |= kDone;
        }
        stamps[idx] = stamp;
        if (cls == kOccupied) break;
        if ((stamp & kNear) != 0) suspect = true, fast_mask = kFastMask;
      }
      // Nearest face crossing; ties go to x, then y, then z (as in vsep::traverse).
      if (tz < (ty < tx ? ty : tx)) {
        if (tz > t_end) break;
        kz += sz, idx += iz, tz += dz;
      } else if (ty < tx) {
        if (ty > t_end) break;
        ky += sy, idx += iy, ty += dy;
      } else {
        if (tx > t_end) break;
        kx += sx, idx += ix, tx += dx;
      }
    }
  }
  // Phase 3: the voxels the marches left undecided, by their own line of sight.
  for (const GainScratch::Visited& v : s.visited) {
    uint32_t& stamp = stamps[v.idx];
    if ((stamp & kDone) != 0) continue;
    stamp |= kDone;
    if (line_of_sight_clear(o, grid.center_of(v.key), v.key, inv_r, classes))
      ++n[stamp >> kClassShift & 3u];
  }
  counts.unknown = n[kUnknown];
  counts.free = n[kFree];
  counts.occupied = n[kOccupied];
  return counts;
}

template ExplorationCounts GainEvaluator::Impl::exploration<const DenseClasses>(const VoxelGrid&,
                                                                                const DenseClasses&,
                                                                                const State4&,
                                                                                GainScratch&) const;
template ExplorationCounts GainEvaluator::Impl::exploration<AccessorClasses>(const VoxelGrid&,
                                                                             AccessorClasses&,
                                                                             const State4&,
                                                                             GainScratch&) const;

}  // namespace vsep
