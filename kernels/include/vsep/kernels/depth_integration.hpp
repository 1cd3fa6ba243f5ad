#pragma once
// Depth integration: ray-cast occupancy updates of the grid from a depth image or a point
// cloud, with OctoMap's insertPointCloud semantics. Poses and points in the world frame,
// depths and ranges in metres.
//
// For each measured endpoint, the voxels on the ray from the sensor origin are marked free and
// the endpoint voxel occupied: the voxels of the Amanatides-Woo walk of traverse() (dda.hpp;
// ties at faces x before y before z). Rays longer than max_range_m are cut at the range: free
// up to that point (the voxel containing the cut point excluded, as OctoMap does) and nothing
// occupied. Every voxel is updated at most once per scan, occupied winning over free. Rays are
// also clipped to the grid's extent (bounds + margin): outside it nothing is stored.
//
// Invalid input is rejected before anything is touched, so a rejected scan leaves the map
// unchanged: non-finite pose, invalid intrinsics, wrong image type or size, non-finite or
// non-positive max range, a scan that would push the grid past its memory cap.
// Individual invalid measurements (depth NaN, +-Inf, <= 0, or below min_range_m; non-finite
// points; points equal to the sensor origin) are skipped and counted in rays_skipped, never
// integrated: a depth of 0 or NaN means "no return". Finite endpoints far outside the
// extent are fine: the ray is cut at max_range_m and clipped to the extent.
//
// The map equals the per-ray DDA reference (tests/support/reference_integration) exactly; how
// the kernels get there (a per-voxel decision for depth images, per-ray slab walks otherwise):
// docs/kernels/depth_integration.md.
//
// Threading: pixels, voxels and rays are processed in parallel with TBB; the marks are a set
// applied in sorted block-key order, so the map is bit-identical for any thread count. Run
// inside a tbb::task_arena to bound the threads used.

#include <opencv2/core/mat.hpp>
#include <span>
#include <string>
#include <vector>

#include "vsep/kernels/voxel_grid.hpp"

namespace vsep {

struct IntegrationConfig {
  double max_range_m = 5.0;  // d_max^sensor
  double min_range_m = 0.0;  // measurements closer than this are skipped
  int pixel_stride = 1;      // integrate every n-th pixel in u and v
};

enum class IntegrationStatus {
  kOk = 0,
  kInvalidPose,        // T_W_C / origin not finite, or T_W_C not rigid
  kInvalidIntrinsics,  // not finite, non-positive focal length or size
  kInvalidImage,       // empty, not CV_32FC1, or size differs from the intrinsics
  kInvalidConfig,      // range or stride out of range
  kMemoryCapExceeded,  // the scan would allocate blocks beyond GridConfig::max_memory_bytes
};

[[nodiscard]] const char* to_string(IntegrationStatus s);

struct IntegrationResult {
  IntegrationStatus status = IntegrationStatus::kOk;
  std::string message;                  // empty when ok
  std::size_t rays = 0;                 // measurements traced
  std::size_t rays_skipped = 0;         // invalid or too close: skipped
  std::size_t rays_clipped_range = 0;   // longer than max range: free only
  std::size_t rays_clipped_extent = 0;  // leaving the map extent
  std::size_t voxels_hit = 0;           // distinct voxels updated as occupied
  std::size_t voxels_miss = 0;          // distinct voxels updated as free
  std::size_t blocks_allocated = 0;
  /// Indices of blocks in which some voxel's occupied-ness flipped, ascending.
  std::vector<uint32_t> blocks_changed;

  [[nodiscard]] bool ok() const { return status == IntegrationStatus::kOk; }
};

/// Depth image: CV_32FC1 metric z-depth in the optical frame of the camera with pose
/// T_W_C. Non-contiguous views (ROIs) are fine.
[[nodiscard]] IntegrationResult integrate_depth(VoxelGrid& grid, const cv::Mat& depth_m,
                                                const PinholeIntrinsics& K, const Pose& T_W_C,
                                                const IntegrationConfig& config);

/// Point cloud in world coordinates measured from sensor origin `origin_W`.
[[nodiscard]] IntegrationResult integrate_points(VoxelGrid& grid, std::span<const Vec3d> points_W,
                                                 const Vec3d& origin_W,
                                                 const IntegrationConfig& config);

}  // namespace vsep
