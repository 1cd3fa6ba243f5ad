#pragma once
// Slow reference of depth integration: per ray traverse() (the tested DDA) into a std::map,
// the same range cut and extent clip, occupied winning, applied in key order. The fast
// kernel (slab walks, shared tile walks) must agree with it voxel by voxel.

#include <span>

#include "vsep/kernels/depth_integration.hpp"

namespace vsep::test {

void reference_integrate_points(VoxelGrid& grid, std::span<const Vec3d> points_W,
                                const Vec3d& origin_W, const IntegrationConfig& config);

struct VoxelDiff {
  uint64_t compared = 0;  // voxels known to either map (whole extent)
  uint64_t differ = 0;    // different log-odds or known in one only
};
[[nodiscard]] VoxelDiff diff_maps(const VoxelGrid& a, const VoxelGrid& b);

}  // namespace vsep::test
