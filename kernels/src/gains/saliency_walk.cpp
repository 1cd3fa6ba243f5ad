// The saliency gain of a vertex, eq. (11): the salient candidates in range and frustum, each
// decided by one line of sight walked from the voxel back to the vertex (gains.hpp states the
// contract). Unknown voxels block these walks as occupied ones do, so they stay grid walks: the
// Embree scene of the map holds occupied voxels only.

#include <algorithm>
#include <cassert>
#include <cmath>
#include <cstdint>
#include <limits>
#include <type_traits>
#include <utility>

#include "evaluator_impl.hpp"
#include "line_of_sight.hpp"

namespace vsep {

template <class Classes>
double GainEvaluator::Impl::saliency(const VoxelGrid& grid, Classes& classes, const State4& xi,
                                     const SalientIndex& salient, GainScratch& s) const {
  if (sees_nothing(grid, xi)) return 0.0;
  const Frustum frustum(config.camera, R_B_C, xi);
  const Vec3d& o = xi.position;
  const double range_sq = config.camera.max_range_m * config.camera.max_range_m;
  const double inv_r = grid.inv_resolution();

  // Where the walks read the voxels' classes. On the dense copy, its bytes, by an index
  // stepped along: a walk starts at m, in an allocated block, and stops at its first voxel
  // that is not free, so it never leaves the copy (every free voxel is in an allocated block,
  // and the copy has a voxel of margin around them; a viewpoint outside it is never reached:
  // idx0 = -1). On the hash map, the saliency stamp cube caches its classes: walks
  // towards neighbouring salient voxels cross the same voxels. Stamp: epoch << 2 | class.
  constexpr bool kDense = std::is_same_v<std::remove_const_t<Classes>, DenseClasses>;
  const VoxelKey k0 = grid.key_of(o);
  // A voxel's index in what the walks read: the dense copy, or the stamp cube around k0.
  // (The strides are constants, not an array the index lambda captures: that cost 4 % of the
  // kernel's instructions in reloads.)
  // (Plain variables, not a structured binding: clang 14, the fuzz build's compiler, cannot
  // capture a binding in a lambda.)
  const std::pair<int64_t, int64_t> strides = [&]() -> std::pair<int64_t, int64_t> {
    if constexpr (kDense)
      return {classes.nx, int64_t{classes.nx} * classes.ny};
    else
      return {side, int64_t{side} * side};
  }();
  const int64_t row = strides.first, slice = strides.second;
  const int64_t stride[3] = {1, row, slice};
  auto index_of = [&classes, k0, row, slice, h = half](const VoxelKey& k) -> int64_t {
    if constexpr (kDense)
      return static_cast<int64_t>(classes.index(k));
    else
      return (k.z - k0.z + h) * slice + (k.y - k0.y + h) * row + (k.x - k0.x + h);
  };
  bool k0_in = true;  // the viewpoint's voxel is where the walks read
  if constexpr (kDense) k0_in = classes.contains(k0);
  const int64_t idx0 = k0_in ? index_of(k0) : -1;
  uint32_t epoch_bits = 0, free_stamp = 0;
  uint32_t* stamps = nullptr;
  const uint8_t* const dense_cls = dense_classes(classes);
  if constexpr (!kDense) {
    s.next_saliency_epoch(static_cast<std::size_t>(side) * side * side);
    epoch_bits = s.saliency_epoch << 2;
    free_stamp = epoch_bits | kFree;
    stamps = s.saliency_stamps.data();
  }
  // Whether the voxel (kx, ky, kz) at index idx of the walk is free.
  auto is_free = [&](int64_t idx, int32_t kx, int32_t ky, int32_t kz)
      __attribute__((always_inline)) {
    if constexpr (kDense) {
      assert(idx >= 0 &&
             static_cast<std::size_t>(idx) < classes.cls.size() - DenseClasses::kReadPad);
      return (dense_cls[idx] & 3u) == kFree;
    } else {
      assert(idx >= 0 && static_cast<std::size_t>(idx) < s.saliency_stamps.size());
      uint32_t stamp = stamps[idx];
      if (stamp != free_stamp && (stamp & ~3u) != epoch_bits) {  // first visit in this call
        stamp = epoch_bits | classes(VoxelKey{kx, ky, kz});
        stamps[idx] = stamp;
      }
      return stamp == free_stamp;
    }
  };
  const Vec3d sv = o * inv_r;  // the DDA runs in voxel units, as vsep::traverse does
  // Parameters (0 .. 1 along the line of sight) this close count as a tie: far above the
  // rounding of either walk's parameters (~1e-15), so no exact crossing is missed. A false
  // alarm only costs the reference's walk for that line of sight.
  constexpr double kTieEps = 1e-9;

  double gain = 0.0;
  const std::size_t n_buckets = salient.balls.cull(frustum, s.kept);
  for (std::size_t kb = 0; kb < n_buckets; ++kb) {
    const SalientIndex::Bucket& bucket = salient.buckets[s.kept[kb]];
    for (uint32_t q = bucket.begin; q < bucket.end; ++q) {
      const SalientPoint& p = salient.points[q];
      const Vec3d to_m = p.centre - o;
      const double z_sq = to_m.squaredNorm();
      if (z_sq > range_sq || !frustum.contains_offset(to_m, z_sq)) continue;
      // One line of sight o -> centre of m through free voxels only; m itself does not block.
      const int64_t idx_m = index_of(p.key);
      // Walked from m towards the viewpoint: blockers sit mostly next to the target (a
      // surface seen at a slant, unknown space behind it), so blocked walks end early (a third
      // fewer steps on box_room_half). The voxels are those of vsep::traverse from the
      // viewpoint except at exact edge crossings, which hand over to traverse's own walk
      // (below). In voxel units, parameter 0 .. 1.
      const Vec3d cv = p.centre * inv_r;
      const Vec3d d = sv - cv;
      double tx, ty, tz, dx, dy, dz;
      int32_t sx, sy, sz;
      int64_t ix, iy, iz;
      dda_axis(d.x(), 1.0 / d.x(), cv.x(), p.key.x, 1.0, stride[0], tx, dx, sx, ix);
      dda_axis(d.y(), 1.0 / d.y(), cv.y(), p.key.y, 1.0, stride[1], ty, dy, sy, iy);
      dda_axis(d.z(), 1.0 / d.z(), cv.z(), p.key.z, 1.0, stride[2], tz, dz, sz, iz);
      int32_t kx = p.key.x, ky = p.key.y, kz = p.key.z;
      int64_t idx = idx_m;
      // The walk reaches the viewpoint's voxel after |Δk|_1 steps; the budget only guards
      // against rounding.
      int64_t budget =
          std::abs(p.key.x - k0.x) + std::abs(p.key.y - k0.y) + std::abs(p.key.z - k0.z) + 2;
      bool visible = true, tie = false;
      while (idx != idx0) {  // m itself does not block; the viewpoint's voxel is checked
        if (--budget < 0) {
          visible = false;
          break;
        }
        // Two axes crossing at (nearly) the same point: an edge or corner crossed exactly,
        // where the order of the two steps decides which voxel is entered. The reference
        // breaks such ties by its own parameters from o, which this walk from m does not
        // reproduce, so it hands the line of sight to the reference's own walk (viewpoints on
        // the voxel lattice make these common; random viewpoints never come this close).
        // (The axis taken has the least parameter; the next crossing is the least of the
        // other two.)
        if (tz < (ty < tx ? ty : tx)) {
          if (std::min(tx, ty) - tz <= kTieEps) {
            tie = true;
            break;
          }
          kz += sz, idx += iz, tz += dz;
        } else if (ty < tx) {
          if (std::min(tx, tz) - ty <= kTieEps) {
            tie = true;
            break;
          }
          ky += sy, idx += iy, ty += dy;
        } else {
          if (std::min(ty, tz) - tx <= kTieEps) {
            tie = true;
            break;
          }
          kx += sx, idx += ix, tx += dx;
        }
        if (!is_free(idx, kx, ky, kz)) {  // unknown or occupied: blocked
          visible = false;
          break;
        }
      }
      if (tie) {
        if constexpr (std::is_same_v<std::remove_const_t<Classes>, DenseClasses>)
          visible = line_of_sight_clear(o, p.centre, p.key, inv_r, classes, 0.0, kBlocksSaliency);
        else
          visible = line_of_sight_clear(o, p.centre, p.key, inv_r, classes, kBlocksSaliency);
      }
      if (visible)
        gain += saliency_term(p.saliency, z_sq, config.tau, config.fx, config.fy);  // eq. (11)
    }
  }
  return gain;
}

template double GainEvaluator::Impl::saliency<const DenseClasses>(
    const VoxelGrid&, const DenseClasses&, const State4&, const SalientIndex&, GainScratch&) const;
template double GainEvaluator::Impl::saliency<AccessorClasses>(const VoxelGrid&, AccessorClasses&,
                                                               const State4&, const SalientIndex&,
                                                               GainScratch&) const;

}  // namespace vsep
