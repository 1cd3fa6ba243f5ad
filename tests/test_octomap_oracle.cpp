// OctoMap as the oracle of depth integration: the same scans into octomap::OcTree via
// insertPointCloud (same occupancy model, resolution, key alignment and 5 m range) and into
// our grid; every voxel of the bounds that either map knows is compared.
//
// Residual differences come from the two DDAs, not the semantics: OctoMap computes rays in
// float (points, origin, normalised direction), breaks face-crossing ties z before y before
// x (we go x, y, z, as traverse()), and ends a ray early when its accumulated t_max passes
// the length. On the demo scans one voxel of 12532 differs (printed below): voxel (5, 25, 5),
// right below the camera of scan 3, which sits exactly on a voxel corner (1.0, 5.0, 1.2 m
// are multiples of r = 0.2), so its rays start with a three-way tie at t = 0 that the two
// implementations resolve differently (OctoMap also sees the origin rounded to float).

#include <gtest/gtest.h>

#include <cstdio>

#include "support/demo_scans.hpp"
#include "support/octomap_reference.hpp"
#include "support/room_scene.hpp"
#include "support/test_paths.hpp"
#include "vsep/io/scan_dataset.hpp"
#include "vsep/kernels/depth_integration.hpp"

namespace vsep {
namespace {

// What the code achieves, measured (issue 28; was "agreement >= 99.5 %", i.e. 62 voxels of
// 12532): one voxel known to OctoMap only, the corner tie explained above, and the same
// log-odds, bit for bit, in every voxel both maps know.
constexpr uint64_t kMaxDifferentVoxels = 1;

GridConfig config_of(const io::ScanDataset& d) {
  GridConfig c;
  c.resolution_m = d.resolution_m;
  c.bounds = d.bounds;
  return c;
}

std::vector<Vec3d> as_float_points(std::vector<Vec3d> pts) {
  for (Vec3d& p : pts)
    p = p.cast<float>().cast<double>();
  return pts;
}

// The committed demo dataset (mm-quantised PNGs), through integrate_depth.
TEST(OctoMapOracle, DemoScansAgreeVoxelByVoxel) {
  const io::ScanDataset d = io::load_scan_dataset(test::data_path("scans/room"));
  VoxelGrid grid(config_of(d));
  auto tree = test::make_octree(grid.config());
  IntegrationConfig ic;
  ic.max_range_m = d.max_range_m;
  std::size_t rays = 0, cut = 0;
  for (std::size_t i = 0; i < d.scans.size(); ++i) {
    const cv::Mat depth = io::load_depth(d, i);
    const Pose& T = d.scans[i].T_W_C;
    const IntegrationResult res = integrate_depth(grid, depth, d.K, T, ic);
    ASSERT_TRUE(res.ok()) << res.message;
    rays += res.rays;
    cut += res.rays_clipped_range;
    test::insert_scan_octomap(*tree, test::unproject_depth(depth, d.K, T), T.translation(),
                              d.max_range_m);
  }
  const test::MapAgreement m = test::compare_in_bounds(grid, *tree);
  std::printf("[ oracle   ] %zu scans, %zu rays (%zu beyond the 5 m range): %s\n", d.scans.size(),
              rays, cut, m.summary().c_str());
  EXPECT_GT(cut, 1000u) << "the scans must include max-range rays";
  EXPECT_LE(m.compared - m.agree, kMaxDifferentVoxels) << m.summary();
  EXPECT_EQ(m.log_odds_differ, 0u) << m.summary();
  EXPECT_GT(m.compared, 10000u);
}

// The same points for both (rounded to float, OctoMap's type): differences are the DDAs only.
TEST(OctoMapOracle, IdenticalFloatPointsAgreeVoxelByVoxel) {
  const io::ScanDataset d = test::demo_scan_metadata();
  const std::vector<cv::Mat> depth = test::render_demo_scans(d);
  VoxelGrid grid(config_of(d));
  auto tree = test::make_octree(grid.config());
  IntegrationConfig ic;
  ic.max_range_m = d.max_range_m;
  for (std::size_t i = 0; i < d.scans.size(); ++i) {
    const Vec3d origin = d.scans[i].T_W_C.translation().cast<float>().cast<double>();
    const auto pts = as_float_points(test::unproject_depth(depth[i], d.K, d.scans[i].T_W_C));
    ASSERT_TRUE(integrate_points(grid, pts, origin, ic).ok());
    test::insert_scan_octomap(*tree, pts, origin, d.max_range_m);
  }
  const test::MapAgreement m = test::compare_in_bounds(grid, *tree);
  std::printf("[ oracle   ] exact float points: %s\n", m.summary().c_str());
  EXPECT_LE(m.compared - m.agree, kMaxDifferentVoxels) << m.summary();
  EXPECT_EQ(m.log_odds_differ, 0u) << m.summary();
  EXPECT_GT(m.compared, 10000u);
}

// The analytic single-ray cases agree with OctoMap exactly (no ties involved).
TEST(OctoMapOracle, AnalyticRaysAgreeExactly) {
  GridConfig c;
  c.resolution_m = 0.25;
  c.bounds = {Vec3d(0, 0, 0), Vec3d(4, 4, 2)};
  struct Case {
    Vec3d origin, end;
    double range;
  };
  const std::vector<Case> cases = {
      {{0.375, 1.125, 1.125}, {2.125, 1.125, 1.125}, 5.0},  // one ray
      {{0.5, 1.0, 1.0}, {2.1, 1.0, 1.0}, 5.0},              // along a voxel boundary
      {{0.375, 1.125, 1.125}, {2.0, 1.125, 1.125}, 5.0},    // endpoint on a face
      {{0.375, 1.125, 1.125}, {3.875, 1.125, 1.125}, 1.0},  // max range
      {{0.3, 0.7, 0.4}, {3.1, 2.9, 1.7}, 5.0},              // oblique
  };
  for (const Case& k : cases) {
    VoxelGrid grid(c);
    auto tree = test::make_octree(c);
    IntegrationConfig ic;
    ic.max_range_m = k.range;
    const std::vector<Vec3d> pts{k.end};
    ASSERT_TRUE(integrate_points(grid, pts, k.origin, ic).ok());
    test::insert_scan_octomap(*tree, pts, k.origin, k.range);
    const test::MapAgreement m = test::compare_in_bounds(grid, *tree);
    EXPECT_EQ(m.agree, m.compared) << m.summary();
    EXPECT_GT(m.compared, 0u);
  }
}

}  // namespace
}  // namespace vsep
