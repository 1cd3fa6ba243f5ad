#pragma once
// Collision checking of robot motions on the voxel grid.
//
// The robot is an axis-aligned box (the paper's collision box, 0.85 x 0.85 x 0.25 m by
// default; a yaw-symmetric footprint, so it is not rotated with ψ). A straight motion is
// admissible when every voxel that the box swept along the segment touches is known free.
// Unknown voxels count as blocked, as do voxels outside the map extent.
//
// Exactness: a voxel V touches the swept box (the Minkowski sum of the segment and the box
// B) exactly when the segment intersects the Minkowski sum of V and B, i.e. V grown by the
// half extents of B. We test that with a slab test for each voxel of the swept volume's
// bounding box, so thin walls and corners are never missed, whatever the edge direction.
//
// Voxels that meet the robot's own box at its current position are exempt, whatever their
// state: the robot is there, so that space is free even where the camera has not seen it
// (it looks forward and down), and a spurious occupied voxel inside the box cannot trap it.
//
// Threading: const, reentrant; any number of threads may check at once on the same grid.

#include "vsep/kernels/voxel_grid.hpp"

namespace vsep {

struct CollisionConfig {
  Vec3d box_size_m{0.85, 0.85, 0.25};
};

void validate(const CollisionConfig& c);

class CollisionChecker {
 public:
  /// `robot_position` is where the robot is now; its box is treated as free.
  CollisionChecker(const VoxelGrid& grid, const CollisionConfig& config,
                   const Vec3d& robot_position);

  /// The box centred at p lies in free space.
  [[nodiscard]] bool point_free(const Vec3d& p) const { return segment_free(p, p); }
  /// The box swept from a to b lies in free space.
  [[nodiscard]] bool segment_free(const Vec3d& a, const Vec3d& b) const;

  [[nodiscard]] const Vec3d& half_extents() const { return half_; }
  /// The resolution of the grid checked against.
  [[nodiscard]] double resolution() const { return grid_->resolution(); }

 private:
  const VoxelGrid* grid_;
  Vec3d half_;
  Vec3d exempt_min_, exempt_max_;  // the robot's own box
};

}  // namespace vsep
