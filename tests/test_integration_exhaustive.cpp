// Depth integration against the slow exhaustive reference, voxel by voxel and exactly.
//
// The depth-image kernel decides the scan's voxel set voxel by voxel (robust ray-box tests,
// the exact per-ray DDA only where a test is not robust). Its result must be the plain
// per-ray DDA union: tests/support/reference_integration (traverse() of every ray into a
// std::map, occupied winning). The scans are chosen for the cases where the two could part:
//   - the frozen benchmark scan: camera exactly on a voxel corner, rays through the window
//     leaving the map extent, rays cut at the 5 m range;
//   - a level camera exactly on voxel faces with integer principal point, so the centre row
//     and column of rays run exactly inside voxel face planes;
//   - a generic oblique pose with a pixel stride of 2 and a minimum range;
//   - a finer grid (r = 0.1 m) and a short range, so that most rays are cut at the range;
//   - a camera a micrometre off voxel faces: the voxels touching it are walked per ray.
// Every one must give the same log-odds in every voxel (kMaxDifferingVoxels = 0), and the
// same map for 1 and 2 threads.

#include <gtest/gtest.h>
#include <tbb/task_arena.h>

#include <cstdio>

#include "support/reference_integration.hpp"
#include "support/room_scene.hpp"
#include "vsep/io/map_file.hpp"
#include "vsep/kernels/depth_integration.hpp"

namespace vsep {
namespace {

constexpr uint64_t kMaxDifferingVoxels = 0;  // the kernel is exact, not approximate

struct Scan {
  const char* name;
  PinholeIntrinsics K;
  Pose T_W_C;
  double resolution_m;
  IntegrationConfig config;
};

Pose camera(double x, double y, double z, double yaw_deg, double pitch_down_deg) {
  constexpr double kDeg = 3.14159265358979323846 / 180.0;
  return body_pose(State4{Vec3d(x, y, z), yaw_deg * kDeg}) * camera_mount(pitch_down_deg * kDeg);
}

IntegrationConfig config(double max_range_m, int stride = 1, double min_range_m = 0.0) {
  IntegrationConfig c;
  c.max_range_m = max_range_m;
  c.pixel_stride = stride;
  c.min_range_m = min_range_m;
  return c;
}

std::vector<Scan> scans() {
  const PinholeIntrinsics half{230.0, 230.0, 188.0, 120.0, 376, 240};  // integer centre
  return {
      {"benchmark scan (camera on a voxel corner)", test::bench_camera(), test::bench_pose(), 0.2,
       config(5.0)},
      {"level camera on voxel faces, rays in face planes", half, camera(4.0, 3.0, 1.4, 0, 0), 0.2,
       config(5.0)},
      {"oblique camera, stride 2, min range 0.3 m", half, camera(2.33, 1.71, 1.23, 37, 12), 0.2,
       config(5.0, 2, 0.3)},
      {"r = 0.1 m, 2 m range", half, camera(6.5, 4.0, 1.5, -150, 10), 0.1, config(2.0)},
      {"camera 1 um off voxel faces (every ray walked exactly near it)", half,
       camera(4.0 + 1e-6, 3.0 - 1e-6, 1.4, 20, 10), 0.2, config(5.0)},
  };
}

GridConfig grid_config(const test::BoxScene& room, double r) {
  GridConfig g;
  g.resolution_m = r;
  g.bounds = room.bounds;
  return g;
}

/// The pixels the kernel integrates (every stride-th), as world points for the reference.
std::vector<Vec3d> lattice_points(const cv::Mat& depth, const Scan& s) {
  cv::Mat strided = depth.clone();
  for (int v = 0; v < strided.rows; ++v)
    for (int u = 0; u < strided.cols; ++u)
      if (u % s.config.pixel_stride || v % s.config.pixel_stride) strided.at<float>(v, u) = 0.0f;
  return test::unproject_depth(strided, s.K, s.T_W_C);
}

TEST(IntegrationExhaustive, DepthKernelEqualsThePerRayDdaUnionExactly) {
  const test::BoxScene room = test::demo_room();
  for (const Scan& s : scans()) {
    const cv::Mat depth = test::render_depth(room, s.K, s.T_W_C, 20.0);
    VoxelGrid fast(grid_config(room, s.resolution_m)), ref(grid_config(room, s.resolution_m));
    const IntegrationResult res = integrate_depth(fast, depth, s.K, s.T_W_C, s.config);
    ASSERT_TRUE(res.ok()) << res.message;
    test::reference_integrate_points(ref, lattice_points(depth, s), s.T_W_C.translation(),
                                     s.config);
    const test::VoxelDiff d = test::diff_maps(fast, ref);
    std::printf(
        "[ exact    ] %s: %zu rays (%zu range-cut, %zu leave the extent), %llu of %llu "
        "voxels differ\n",
        s.name, res.rays, res.rays_clipped_range, res.rays_clipped_extent,
        static_cast<unsigned long long>(d.differ), static_cast<unsigned long long>(d.compared));
    EXPECT_LE(d.differ, kMaxDifferingVoxels) << s.name;
    EXPECT_GT(d.compared, 1000u) << s.name;
    EXPECT_EQ(res.voxels_hit + res.voxels_miss, d.compared) << s.name;
  }
}

TEST(IntegrationExhaustive, MapIsBitIdenticalForOneAndTwoThreads) {
  const test::BoxScene room = test::demo_room();
  for (const Scan& s : scans()) {
    const cv::Mat depth = test::render_depth(room, s.K, s.T_W_C, 20.0);
    VoxelGrid one(grid_config(room, s.resolution_m)), two(grid_config(room, s.resolution_m));
    IntegrationResult r1, r2;
    tbb::task_arena(1).execute([&] { r1 = integrate_depth(one, depth, s.K, s.T_W_C, s.config); });
    tbb::task_arena(2).execute([&] { r2 = integrate_depth(two, depth, s.K, s.T_W_C, s.config); });
    ASSERT_TRUE(r1.ok() && r2.ok());
    EXPECT_EQ(io::encode_map(one), io::encode_map(two)) << s.name;
    EXPECT_EQ(r1.blocks_changed, r2.blocks_changed) << s.name;
    EXPECT_EQ(r1.rays, r2.rays) << s.name;
    EXPECT_EQ(r1.rays_skipped, r2.rays_skipped) << s.name;
  }
}

}  // namespace
}  // namespace vsep
