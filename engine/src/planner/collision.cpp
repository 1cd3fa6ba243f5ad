#include "vsep/engine/planner/collision.hpp"

#include <algorithm>
#include <bit>
#include <cstdint>
#include <stdexcept>

#ifdef __SSE2__
#include <xmmintrin.h>
#endif

#include "vsep/kernels/voxel_key.hpp"

namespace vsep {

void validate(const CollisionConfig& c) {
  if (!c.box_size_m.allFinite() || (c.box_size_m.array() < 0.0).any())
    throw std::invalid_argument("CollisionConfig: box_size_m must be finite and >= 0");
}

CollisionChecker::CollisionChecker(const VoxelGrid& grid, const CollisionConfig& config,
                                   const Vec3d& robot_position)
    : grid_(&grid), half_(0.5 * config.box_size_m) {
  validate(config);
  exempt_min_ = robot_position - half_;
  exempt_max_ = robot_position + half_;
}

namespace {

/// Does segment a + t (b - a), t in [0, 1], meet the closed box [lo, hi]?
bool segment_meets_box(const Vec3d& a, const Vec3d& d, const Vec3d& lo, const Vec3d& hi) {
  double t0 = 0.0, t1 = 1.0;
  for (int i = 0; i < 3; ++i) {
    if (d[i] == 0.0) {
      if (a[i] < lo[i] || a[i] > hi[i]) return false;
      continue;
    }
    double ta = (lo[i] - a[i]) / d[i], tb = (hi[i] - a[i]) / d[i];
    if (ta > tb) std::swap(ta, tb);
    t0 = std::max(t0, ta);
    t1 = std::min(t1, tb);
    if (t0 > t1) return false;
  }
  return true;
}

/// Bit x (0..7) set when the voxel x of the block's row starting at local index `row` is
/// known free: known, and its log-odds below the occupancy threshold (VoxelGrid::state_in's
/// kFree; NaN is not below).
uint32_t free_in_row(const VoxelBlock& block, int row, float lo_occ) {
  static_assert(kBlockSide == 8, "a row is 8 voxels, 8 bits of a known word");
  const auto known =
      static_cast<uint32_t>(block.known[static_cast<std::size_t>(row >> 6)] >> (row & 63)) & 0xFFu;
  if (known == 0) return 0;
  const float* l = block.log_odds.data() + row;
#ifdef __SSE2__
  const __m128 t = _mm_set1_ps(lo_occ);
  const auto below =
      static_cast<uint32_t>(_mm_movemask_ps(_mm_cmplt_ps(_mm_loadu_ps(l), t)) |
                            _mm_movemask_ps(_mm_cmplt_ps(_mm_loadu_ps(l + 4), t)) << 4);
#else
  uint32_t below = 0;
  for (int x = 0; x < kBlockSide; ++x)
    below |= (l[x] < lo_occ ? 1u : 0u) << x;
#endif
  return known & below;
}

}  // namespace

bool CollisionChecker::segment_free(const Vec3d& a, const Vec3d& b) const {
  if (!a.allFinite() || !b.allFinite()) return false;
  const double r = grid_->resolution();
  const Vec3d d = b - a;
  // Voxels whose open interior meets the swept box: keys of its bounding box. A box face
  // lying exactly on a voxel boundary does not touch the next voxel (open interiors).
  const Vec3d lo = a.cwiseMin(b) - half_, hi = a.cwiseMax(b) + half_;
  const double eps = 1e-9 * r;
  const VoxelKey kmin = grid_->key_of(lo + Vec3d::Constant(eps));
  const VoxelKey kmax = grid_->key_of(hi - Vec3d::Constant(eps));
  // Known free (VoxelGrid::state_in's kFree): known and below the occupancy threshold.
  const float lo_occ = grid_->log_odds_occupied();
  // A non-free voxel blocks unless it is exempt or the swept box only touches it. The answer
  // does not depend on the order in which voxels are tested.
  auto blocks = [&](int32_t x, int32_t y, int32_t z) {
    const Vec3d vmin(x * r, y * r, z * r);
    const Vec3d vmax = vmin + Vec3d::Constant(r);
    // Exempt: voxels that meet the robot's own box.
    if ((vmin.array() < exempt_max_.array() - eps).all() &&
        (vmax.array() > exempt_min_.array() + eps).all())
      return false;
    // Shrink by eps so that touching along a face is not a collision.
    return segment_meets_box(a, d, vmin - half_ + Vec3d::Constant(eps),
                             vmax + half_ - Vec3d::Constant(eps));
  };
  // Check the end box first: most rejected edges end in unknown or occupied space.
  for (int pass = 0; pass < 2; ++pass) {
    const VoxelKey pmin = pass == 0 ? grid_->key_of(b - half_ + Vec3d::Constant(eps)) : kmin;
    const VoxelKey pmax = pass == 0 ? grid_->key_of(b + half_ - Vec3d::Constant(eps)) : kmax;
    // A block at a time: one hash probe per block the box meets, the states read inline (the
    // planner's serial work; a GridAccessor::state per voxel cost 52 instructions,
    // BM_PlanIteration/vsep under callgrind).
    const BlockKey bmin = block_of(pmin), bmax = block_of(pmax);
    for (int32_t bz = bmin.z; bz <= bmax.z; ++bz) {
      for (int32_t by = bmin.y; by <= bmax.y; ++by) {
        for (int32_t bx = bmin.x; bx <= bmax.x; ++bx) {
          const VoxelBlock* block = grid_->find_block(BlockKey{bx, by, bz});
          const VoxelKey lo_k = voxel_of(BlockKey{bx, by, bz}, 0);
          const int32_t x0 = std::max(pmin.x, lo_k.x),
                        x1 = std::min(pmax.x, lo_k.x + kBlockSide - 1);
          const int32_t y0 = std::max(pmin.y, lo_k.y),
                        y1 = std::min(pmax.y, lo_k.y + kBlockSide - 1);
          const int32_t z0 = std::max(pmin.z, lo_k.z),
                        z1 = std::min(pmax.z, lo_k.z + kBlockSide - 1);
          // A row of the block at a time: bit x of `known_free` is set when the voxel x of the
          // row is known free; only the others are tested.
          const uint32_t wanted = (2u << (x1 - lo_k.x)) - (1u << (x0 - lo_k.x));
          for (int32_t z = z0; z <= z1; ++z)
            for (int32_t y = y0; y <= y1; ++y) {
              uint32_t known_free = 0;
              if (block != nullptr) {
                const int row = local_index(VoxelKey{lo_k.x, y, z});  // a multiple of 8
                known_free = free_in_row(*block, row, lo_occ);
              }
              for (uint32_t rest = wanted & ~known_free; rest != 0; rest &= rest - 1)
                if (blocks(lo_k.x + std::countr_zero(rest), y, z)) return false;
            }
        }
      }
    }
  }
  return true;
}

}  // namespace vsep
