#pragma once
// Brute-force reference for the DDA: every voxel whose closed cube the segment meets,
// found by an exact slab test of the segment against each voxel of the keys' bounding box.

#include <vector>

#include "vsep/kernels/voxel_key.hpp"

namespace vsep::test {

struct CrossedVoxel {
  VoxelKey key;
  double t_enter = 0.0;  // segment parameter in [0, 1] where it enters the closed cube
  double t_exit = 0.0;   // ... and leaves it; t_exit - t_enter is the overlap
  /// On axes along which the segment is constant, it lies in the half-open [k r, (k+1) r):
  /// a segment running inside a face plane belongs to the voxel above that face only.
  bool half_open = true;
};

/// Voxels of resolution r met by the segment a -> b, sorted by t_enter (slow: tests only).
[[nodiscard]] std::vector<CrossedVoxel> crossed_voxels_reference(const Vec3d& a, const Vec3d& b,
                                                                 double r);

}  // namespace vsep::test
