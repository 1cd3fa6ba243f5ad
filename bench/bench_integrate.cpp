// BM_IntegrateScan: one depth scan into an empty map, vsep (2 threads, 1 thread) against
// OctoMap's insertPointCloud on the same scan.
//
// Frozen input (do not change, or results stop being comparable): the analytic room of
// tests/support/room_scene.cpp seen from bench_pose() by a 752 x 480 camera (fx = fy = 460),
// every pixel integrated, 5 m range, r = 0.2 m, OctoMap's occupancy model. Each iteration
// starts from an empty map; building and destroying the map is not timed. OctoMap gets the
// world points ready-made (its API takes a point cloud); vsep unprojects the depth image
// inside the timed region, so the comparison favours OctoMap slightly.

#include <benchmark/benchmark.h>
#include <tbb/task_arena.h>

#include "support/octomap_reference.hpp"
#include "support/room_scene.hpp"
#include "vsep/kernels/depth_integration.hpp"

namespace vsep {
namespace {

struct FrozenScan {
  test::BoxScene room = test::demo_room();
  PinholeIntrinsics K = test::bench_camera();
  Pose T_W_C = test::bench_pose();
  cv::Mat depth = test::render_depth(room, K, T_W_C, 20.0);
  std::vector<Vec3d> points = test::unproject_depth(depth, K, T_W_C);
  GridConfig grid;
  IntegrationConfig integration;
  FrozenScan() {
    grid.resolution_m = 0.2;
    grid.bounds = room.bounds;
    integration.max_range_m = 5.0;
  }
};

const FrozenScan& frozen() {
  static const FrozenScan s;
  return s;
}

void integrate_vsep(benchmark::State& state, int threads) {
  const FrozenScan& s = frozen();
  tbb::task_arena arena(threads);
  std::size_t rays = 0, voxels = 0;
  for (auto _ : state) {
    state.PauseTiming();
    auto grid = std::make_unique<VoxelGrid>(s.grid);
    state.ResumeTiming();
    IntegrationResult res;
    arena.execute([&] { res = integrate_depth(*grid, s.depth, s.K, s.T_W_C, s.integration); });
    benchmark::DoNotOptimize(res);
    state.PauseTiming();
    if (!res.ok()) state.SkipWithError(res.message.c_str());
    rays += res.rays;
    voxels = res.voxels_hit + res.voxels_miss;
    grid.reset();
    state.ResumeTiming();
  }
  state.SetItemsProcessed(static_cast<int64_t>(rays));
  state.counters["voxels_updated"] = static_cast<double>(voxels);
  state.counters["rays"] = static_cast<double>(s.points.size());
}

void BM_IntegrateScan_vsep(benchmark::State& state) {
  integrate_vsep(state, 2);
}
void BM_IntegrateScan_vsep_1thread(benchmark::State& state) {
  integrate_vsep(state, 1);
}

void BM_IntegrateScan_octomap(benchmark::State& state) {
  const FrozenScan& s = frozen();
  octomap::Pointcloud cloud;
  for (const Vec3d& p : s.points)
    cloud.push_back(static_cast<float>(p.x()), static_cast<float>(p.y()),
                    static_cast<float>(p.z()));
  const Vec3d o = s.T_W_C.translation();
  const octomap::point3d origin(static_cast<float>(o.x()), static_cast<float>(o.y()),
                                static_cast<float>(o.z()));
  std::size_t leaves = 0;
  for (auto _ : state) {
    state.PauseTiming();
    auto tree = test::make_octree(s.grid);
    state.ResumeTiming();
    tree->insertPointCloud(cloud, origin, s.integration.max_range_m, false, false);
    state.PauseTiming();
    leaves = tree->getNumLeafNodes();
    tree.reset();
    state.ResumeTiming();
  }
  state.SetItemsProcessed(static_cast<int64_t>(state.iterations() * cloud.size()));
  state.counters["leaves"] = static_cast<double>(leaves);
  state.counters["rays"] = static_cast<double>(cloud.size());
}

BENCHMARK(BM_IntegrateScan_vsep)
    ->Name("BM_IntegrateScan/vsep")
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();
BENCHMARK(BM_IntegrateScan_vsep_1thread)
    ->Name("BM_IntegrateScan/vsep_1thread")
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();
BENCHMARK(BM_IntegrateScan_octomap)
    ->Name("BM_IntegrateScan/octomap")
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();

}  // namespace
}  // namespace vsep
