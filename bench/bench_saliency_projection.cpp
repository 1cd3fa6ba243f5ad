// Saliency projection (eq. 6-7) and the IOR pass on the integrated room map.
//
// Frozen inputs (do not change, or results stop being comparable): the furnished room of
// tests/support/mapping_scenes integrated at r = 0.2 m from survey_poses(room, 3, 8) (paper
// camera at scale 0.125); the saliency image is a fixed pattern of 16 x 12-pixel tiles;
// the camera is survey pose 12. Scale 25: 320 x 180 at render scale 0.25, every pixel
// (57600 rays); scale 100: 1280 x 720 at full resolution, every 5th pixel (36864 rays).
// threads:N runs inside a tbb::task_arena of N threads.

#include <benchmark/benchmark.h>
#include <tbb/task_arena.h>

#include <string>

#include "support/mapping_scenes.hpp"
#include "vsep/kernels/inhibition.hpp"
#include "vsep/kernels/map_scene.hpp"
#include "vsep/kernels/saliency_projection.hpp"

namespace vsep {
namespace {

const VoxelGrid& room_grid() {
  static const VoxelGrid grid = [] {
    const test::BoxWorld w = test::furnished_room();
    VoxelGrid g(test::room_grid_config(w, 0.2));
    (void)test::integrate_frames(g, w, test::paper_camera(0.125), test::survey_poses(w, 3, 8));
    return g;
  }();
  return grid;
}

SaliencyObservation observation(double scale) {
  SaliencyObservation obs;
  obs.K = test::paper_camera(scale);
  obs.render_scale = scale;
  obs.T_W_C = test::survey_poses(test::furnished_room(), 3, 8)[12];
  obs.saliency = cv::Mat(obs.K.height, obs.K.width, CV_8UC1);
  const int tile_u = static_cast<int>(16 * scale / 0.25),
            tile_v = static_cast<int>(12 * scale / 0.25);
  for (int v = 0; v < obs.K.height; ++v)
    for (int u = 0; u < obs.K.width; ++u)
      obs.saliency.at<uint8_t>(v, u) =
          static_cast<uint8_t>(((u / tile_u) * 37 + (v / tile_v) * 91) % 256);
  return obs;
}

void BM_SaliencyProjection(benchmark::State& state) {
  const double scale = static_cast<double>(state.range(0)) / 100.0;
  tbb::task_arena arena(static_cast<int>(state.range(1)));
  VoxelGrid grid = room_grid();
  MapScene scene;
  scene.build(grid);
  const SaliencyObservation obs = observation(scale);
  const SaliencyMappingConfig config;
  ProjectionResult r;
  float clock = 0.0f;
  for (auto _ : state) {
    arena.execute([&] { r = project_saliency(grid, scene, obs, config, clock); });
    clock += 1.0f;
  }
  state.counters["rays"] = static_cast<double>(r.rays);
  state.counters["voxels"] = static_cast<double>(r.voxels_observed);
  state.SetItemsProcessed(static_cast<int64_t>(state.iterations() * r.rays));
}
BENCHMARK(BM_SaliencyProjection)
    ->Name("BM_SaliencyProjection/vsep")
    ->ArgNames({"scale", "threads"})
    ->Args({25, 1})
    ->Args({25, 2})
    ->Args({100, 1})
    ->UseRealTime()  // threads:2 works on two threads; CPU time would count the caller's only
    ->Unit(benchmark::kMicrosecond);

// The IOR pass over the salient voxels after one projection (beta 0: none is inhibited,
// so every iteration visits the same set).
void BM_InhibitionPass(benchmark::State& state) {
  VoxelGrid grid = room_grid();
  MapScene scene;
  scene.build(grid);
  SaliencyMappingConfig config;
  config.beta = 0.0;
  config.s_thres = 60.0f;  // many salient voxels
  (void)project_saliency(grid, scene, observation(0.25), config, 0.0f);
  InhibitionResult r;
  for (auto _ : state)
    r = apply_inhibition(grid, config, 1.0f);
  state.counters["salient"] = static_cast<double>(r.visited);
  state.SetItemsProcessed(static_cast<int64_t>(state.iterations() * r.visited));
}
BENCHMARK(BM_InhibitionPass)->Name("BM_InhibitionPass/vsep")->Unit(benchmark::kMicrosecond);

}  // namespace
}  // namespace vsep
