#pragma once
// An analytic room for tests, benchmarks and the demo scans of data/scans/room: walls, floor,
// ceiling and furniture as axis-aligned boxes, with exact ray-box depth (slab method). It is
// the ground truth the depth integration is checked against and the frozen input of
// BM_IntegrateScan. Do not change the room or the poses: the committed scans, the benchmark
// numbers and the oracle test's figures all derive from them.

#include <opencv2/core/mat.hpp>
#include <optional>
#include <vector>

#include "vsep/kernels/geometry.hpp"

namespace vsep::test {

struct BoxScene {
  std::vector<Aabb> boxes;
  Aabb bounds;  // V^E: the room's interior volume

  /// Distance t >= 0 along origin + t dir (dir need not be unit) to the first box surface,
  /// or nullopt when the ray leaves without a hit. Origins inside a box hit at t = 0.
  [[nodiscard]] std::optional<double> cast(const Vec3d& origin, const Vec3d& dir) const;
  /// True when p lies inside (or on) a box.
  [[nodiscard]] bool solid(const Vec3d& p) const;
};

/// The 8 x 6 x 3 m room: inner wall faces at x = 0.1, 7.9, y = 0.1, 5.9, floor z = 0.1,
/// ceiling z = 2.9 (mid-voxel at r = 0.2), a window in the x = 7.9 wall and a door in the
/// y = 5.9 wall through which rays see nothing, five pieces of furniture (one with faces on
/// voxel boundaries). Bounds [0, 8] x [0, 6] x [0, 3].
[[nodiscard]] BoxScene demo_room();

/// Camera poses T_W_C of the demo scans (optical frames), 8 of them, some looking along the
/// room so that rays exceed the 5 m range.
[[nodiscard]] std::vector<Pose> demo_room_poses();

/// The 752 x 480 camera of the benchmark (fx = fy = 460, about 78 x 55 degrees).
[[nodiscard]] PinholeIntrinsics bench_camera();
/// The frozen pose of BM_IntegrateScan: looking along the room, 5 m range cuts many rays.
[[nodiscard]] Pose bench_pose();

/// Exact z-depth image (CV_32FC1, metres) of the scene seen by camera K at pose T_W_C: the
/// ray through each pixel centre, 0 where it hits nothing within max_depth_m (no return).
[[nodiscard]] cv::Mat render_depth(const BoxScene& scene, const PinholeIntrinsics& K,
                                   const Pose& T_W_C, double max_depth_m);

/// World points of a depth image (pixels with depth > 0), as integrate_depth unprojects them.
[[nodiscard]] std::vector<Vec3d> unproject_depth(const cv::Mat& depth_m, const PinholeIntrinsics& K,
                                                 const Pose& T_W_C);

}  // namespace vsep::test
