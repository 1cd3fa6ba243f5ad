#pragma once
// OctoMap as the oracle (tests) and baseline (bench) of depth integration: an OcTree set up
// with the grid's parameters and alignment, and a voxel-by-voxel comparison of two maps.

#include <octomap/OcTree.h>

#include <memory>
#include <span>
#include <string>
#include <vector>

#include "vsep/kernels/voxel_grid.hpp"

namespace vsep::test {

/// OcTree with resolution r and the grid's occupancy model (the same float constants, so
/// both maps use the same log-odds). OctoMap keys are our keys + 2^15: the same alignment.
[[nodiscard]] std::unique_ptr<octomap::OcTree> make_octree(const GridConfig& config);

/// octomap::OcTree::insertPointCloud(points, origin, max_range_m) (no lazy eval, no
/// discretisation): OctoMap's per-scan semantics, with points and origin as floats.
void insert_scan_octomap(octomap::OcTree& tree, std::span<const Vec3d> points_W,
                         const Vec3d& origin_W, double max_range_m);

/// Voxel key in OctoMap's key space.
[[nodiscard]] octomap::OcTreeKey octomap_key(const VoxelKey& k);

struct MapAgreement {
  uint64_t compared = 0;                                // voxels in the bounds known to either map
  uint64_t agree = 0;                                   // same state (free / occupied) in both
  uint64_t only_vsep = 0, only_octomap = 0;             // known in one map only
  uint64_t free_vs_occupied = 0, occupied_vs_free = 0;  // vsep state vs OctoMap state
  std::vector<VoxelKey> first_differences;              // up to 10, for the log
  // Over the voxels both maps know: the largest |log-odds(vsep) - log-odds(OctoMap)|, and how
  // many differ at all (both accumulate the same float hit/miss updates and clamp alike).
  double max_log_odds_difference = 0.0;
  uint64_t log_odds_differ = 0;
  [[nodiscard]] double fraction() const {
    return compared == 0 ? 1.0 : static_cast<double>(agree) / static_cast<double>(compared);
  }
  [[nodiscard]] std::string summary() const;
};

/// Compares every voxel whose centre lies in the grid's bounds.
[[nodiscard]] MapAgreement compare_in_bounds(const VoxelGrid& grid, const octomap::OcTree& tree);

}  // namespace vsep::test
