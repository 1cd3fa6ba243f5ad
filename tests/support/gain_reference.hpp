#pragma once
// Exhaustive reference gains on the voxel grid (NBVP's method): every voxel whose centre
// lies in the frustum is tested with its own line of sight, a DDA from the viewpoint to the
// voxel centre. Slow and obviously correct; the fast kernels in vsep/kernels/gains.hpp
// must agree with it. Used by tests/ and by bench/ (BM_*Gain/reference).
//
// Exploration: voxels with centre in the frustum and in V^E; the line of sight is blocked
// by an occupied voxel other than the target (unknown voxels do not block).
// Saliency, eq. (11): occupied voxels labelled salient with centre in the frustum; the line
// of sight is blocked by any voxel other than the target that is not free.
//
// Pure functions; thread-safe for concurrent readers of the grid.

#include <cmath>

#include "vsep/kernels/gains.hpp"

namespace vsep::test {

[[nodiscard]] ExplorationCounts reference_exploration_counts(const VoxelGrid& grid,
                                                             const GainConfig& config,
                                                             const State4& xi);
[[nodiscard]] double reference_exploration_gain(const VoxelGrid& grid, const GainConfig& config,
                                                const State4& xi);
[[nodiscard]] double reference_saliency_gain(const VoxelGrid& grid, const GainConfig& config,
                                             const State4& xi);

}  // namespace vsep::test
