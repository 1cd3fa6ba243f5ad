#include "vsep/engine/planner/collision.hpp"

#include <stdexcept>

#include "vsep/kernels/grid_accessor.hpp"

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
  GridAccessor acc(*grid_);
  // Check the end box first: most rejected edges end in unknown or occupied space.
  for (int pass = 0; pass < 2; ++pass) {
    const VoxelKey pmin = pass == 0 ? grid_->key_of(b - half_ + Vec3d::Constant(eps)) : kmin;
    const VoxelKey pmax = pass == 0 ? grid_->key_of(b + half_ - Vec3d::Constant(eps)) : kmax;
    for (int32_t z = pmin.z; z <= pmax.z; ++z) {
      for (int32_t y = pmin.y; y <= pmax.y; ++y) {
        for (int32_t x = pmin.x; x <= pmax.x; ++x) {
          const VoxelKey k{x, y, z};
          if (acc.state(k) == VoxelState::kFree) continue;
          const Vec3d vmin(x * r, y * r, z * r);
          const Vec3d vmax = vmin + Vec3d::Constant(r);
          // Exempt: voxels that meet the robot's own box.
          if ((vmin.array() < exempt_max_.array() - eps).all() &&
              (vmax.array() > exempt_min_.array() + eps).all())
            continue;
          // Shrink by eps so that touching along a face is not a collision.
          if (segment_meets_box(a, d, vmin - half_ + Vec3d::Constant(eps),
                                vmax + half_ - Vec3d::Constant(eps)))
            return false;
        }
      }
    }
  }
  return true;
}

}  // namespace vsep
