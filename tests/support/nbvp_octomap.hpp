#pragma once
// The NBVP-style baseline of the exploration gain on OctoMap (BM_ExplorationGain/
// octomap_nbvp): the same map copied into an octomap::OcTree voxel by voxel (same resolution
// and key alignment, same log-odds and thresholds, pruned as a mapping server keeps it), and
// the gain computed the way NBVP's RrtTree::gain() does (Bircher et al. 2016,
// ethz-asl/nbvplanner):
//   for every voxel centre in the cube of half-side d_max around the viewpoint, clipped to
//   V^E: skip it when out of range or outside the FoV planes; otherwise look its state up in
//   the octree and test its line of sight with OcTree::computeRayKeys, searching every key
//   of the ray except the target's own (volumetric_mapping's getVisibility with unknown
//   cells not blocking); add w_unmapped / w_occupied / w_free when visible; times r³.
// Each voxel is tested whatever its state, as NBVP does (its weights only pick the sum).
//
// Deliberate differences from the released NBVP, each in the baseline's favour or needed to
// count the same voxel set as the reference: the range test compares the distance with
// d_max (NBVP compares the norm with d_max², so in effect it has no range test); the FoV
// planes have no √2 r inward margin; the plane normals are rotated by the yaw once per
// viewpoint instead of once per voxel; one KeyRay is reused per call (volumetric_mapping
// constructs a fresh 100 000-key KeyRay, 600 kB zero-filled, for every voxel).
//
// NbvpCosts::kAsReleased keeps the same voxel set and results but pays the released code's
// per-voxel costs as well: the FoV normals rotated by the yaw and normalised for every voxel,
// and a fresh KeyRay per line of sight. It is a supplementary measurement of what NBVP as
// released spends, not the baseline of record (kLean).
//
// The saliency gain (eq. 11) the same way, for the planner iteration's baseline
// (BM_PlanIteration/nbvp_octomap): NBVP has none, and the paper (§IV-C) gives the second layer's
// gain the first's cost, O((d_max/r)^4 log V), a line of sight per voxel of the frustum. Here
// the same loop over the cube searches every voxel centre in range and FoV in the octree, and
// only an occupied voxel labelled salient (not inhibited) gets a line of sight, in the
// baseline's favour: computeRayKeys, every key but the target's searched, unknown and occupied
// cells blocking (the released VSEP, as the reference). The labels and S_m, which the released
// code keeps in its octree nodes, come from a hash map of the salient voxels built at
// construction. Same voxel set (the grid's extent, not only V^E) and term as
// reference_saliency_gain.
//
// Lifetime: NbvpOctomapGain keeps a pointer to the tree, which must outlive it.
// Thread safety: gain() is const and allocation-free after construction apart from its
// KeyRay; concurrent calls are safe (OcTree search is read-only) but NBVP runs it on one
// thread, and so does the benchmark.

#include <octomap/OcTree.h>

#include <memory>
#include <unordered_map>

#include "vsep/kernels/gains.hpp"

namespace vsep::test {

/// The grid's known voxels as an OcTree (unknown voxels absent), thresholds copied, pruned.
[[nodiscard]] std::unique_ptr<octomap::OcTree> to_octree(const VoxelGrid& grid);

enum class NbvpCosts { kLean, kAsReleased };

class NbvpOctomapGain {
 public:
  /// `grid` provides V^E (as voxel keys) and the salient voxels with their S_m (copied), and
  /// must match the tree's resolution.
  NbvpOctomapGain(const octomap::OcTree& tree, const VoxelGrid& grid, const GainConfig& config,
                  NbvpCosts costs = NbvpCosts::kLean);

  [[nodiscard]] ExplorationCounts counts(const State4& xi) const;
  [[nodiscard]] double gain(const State4& xi) const;
  /// Saliency gain of one vertex, eq. (11) (inner sum).
  [[nodiscard]] double saliency_gain(const State4& xi) const;

 private:
  /// visit(centre, octree point) for every voxel centre of the cube of half-side d_max around
  /// the viewpoint, clipped to the keys [lo_key, hi_key], within range and inside the four FoV
  /// planes.
  template <class Visit>
  void for_each_in_view(const State4& xi, const VoxelKey& lo_key, const VoxelKey& hi_key,
                        Visit&& visit) const;

  const octomap::OcTree* tree_;
  GainConfig config_;
  VoxelKey bounds_min_, bounds_max_;  // V^E, the exploration gain's voxels
  VoxelKey extent_min_, extent_max_;  // the grid's extent, the saliency gain's (as the reference)
  NbvpCosts costs_;
  Vec3d normals_C_[4];  // inward normals of the four FoV planes, camera frame
  Vec3d normals_B_[4];  // the same in the body frame
  std::unordered_map<octomap::OcTreeKey, float, octomap::OcTreeKey::KeyHash> salient_;  // S_m
};

}  // namespace vsep::test
