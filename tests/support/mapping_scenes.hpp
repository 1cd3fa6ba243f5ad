#pragma once
// Analytic box worlds, their depth images, integrated room maps, and the DDA reference for
// first-hit queries: ground truth and frozen inputs for the map-scene and saliency-mapping
// tests and benchmarks.

#include <opencv2/core/mat.hpp>
#include <optional>
#include <vector>

#include "vsep/kernels/map_scene.hpp"
#include "vsep/kernels/voxel_grid.hpp"

namespace vsep::test {

/// The inside of `room` (its walls, floor and ceiling are surfaces) plus solid boxes.
struct BoxWorld {
  Aabb room;
  std::vector<Aabb> solids;

  /// Distance along the unit direction to the first surface, or +inf.
  [[nodiscard]] double raycast(const Vec3d& origin, const Vec3d& dir) const;
};

/// Frozen: a 10 x 6 x 3 m room with a table, a pillar, a cabinet in a corner and a
/// 0.1 m thick partition wall (thinner than a voxel). Do not change; benchmarks use it.
[[nodiscard]] BoxWorld furnished_room();

/// z-depth image (CV_32FC1) of the world seen by a pinhole camera at T_W_C.
[[nodiscard]] cv::Mat render_depth(const BoxWorld& world, const PinholeIntrinsics& K,
                                   const Pose& T_W_C);

/// The paper's camera (Table I: f = 704.58/705.71 at 1280 x 720) scaled by `scale`.
[[nodiscard]] PinholeIntrinsics paper_camera(double scale);

/// Camera poses of a survey of the room: a few positions, each turning in yaw steps, with
/// the camera pitched down 17.5 degrees (eta^m).
[[nodiscard]] std::vector<Pose> survey_poses(const BoxWorld& world, int positions, int yaw_steps);

/// Grid config covering the room at resolution r.
[[nodiscard]] GridConfig room_grid_config(const BoxWorld& world, double r);

/// Integrates depth frames of the world from `poses` (camera K, range 5 m) into `grid`.
/// Returns the blocks_changed of the last frame.
std::vector<uint32_t> integrate_frames(VoxelGrid& grid, const BoxWorld& world,
                                       const PinholeIntrinsics& K, const std::vector<Pose>& poses);

/// Reference first hit: 3D DDA through the grid (vsep::traverse + GridAccessor) from
/// origin to origin + t_max dir; the entry distance by a slab test on the hit voxel.
[[nodiscard]] std::optional<MapHit> dda_first_hit(const VoxelGrid& grid, const Vec3d& origin,
                                                  const Vec3d& dir, double t_max);

/// Entry distance (>= 0) of the ray into the voxel's closed box (slab test), or +inf.
[[nodiscard]] double voxel_entry_distance(const VoxelGrid& grid, const VoxelKey& k,
                                          const Vec3d& origin, const Vec3d& dir);

/// Marks voxel k occupied (log-odds at the clamp maximum), allocating its block.
void set_occupied(VoxelGrid& grid, const VoxelKey& k);
/// Marks every voxel of the key box [lo, hi] (inclusive) occupied.
void set_occupied_box(VoxelGrid& grid, const VoxelKey& lo, const VoxelKey& hi);

}  // namespace vsep::test
