// MapScene cost: whole-map build, one frame's update, a frame of camera rays, occlusion
// tests, for each representation; the DDA through the grid as the ray baseline.
//
// Frozen inputs (do not change, or results stop being comparable): the furnished room of
// tests/support/mapping_scenes (10 x 6 x 3 m), integrated from the 24 survey frames
// survey_poses(room, 3, 8) of the paper camera at scale 0.125 (160 x 90 depth), at
// r = 0.2 m (arg 20) or 0.1 m (arg 10). The update is frame 12 of the survey (the first at
// a new position) applied onto frames 0-11; the rays are the 320 x 180 pixel rays of the
// paper camera at scale 0.25 from survey pose 12, cut at 5 m.

#include <benchmark/benchmark.h>

#include <map>
#include <memory>
#include <string>

#include "support/map_scene_backends.hpp"
#include "support/mapping_scenes.hpp"
#include "vsep/kernels/dda.hpp"
#include "vsep/kernels/grid_accessor.hpp"
#include "vsep/kernels/map_scene.hpp"

namespace vsep {
namespace {

constexpr int kUpdateFrame = 12;

struct Fixture {
  std::unique_ptr<VoxelGrid> full;    // all 24 frames
  std::unique_ptr<VoxelGrid> before;  // frames 0..11, with the blocks of `after` allocated
  std::unique_ptr<VoxelGrid> after;   // frames 0..12
  std::vector<uint32_t> changed;      // blocks_changed of frame 12
  std::vector<MapRay> rays;           // one camera frame at scale 0.25
};

const Fixture& fixture(int r_cm) {
  static std::map<int, Fixture> cache;
  auto it = cache.find(r_cm);
  if (it != cache.end()) return it->second;
  const test::BoxWorld w = test::furnished_room();
  const GridConfig gc = test::room_grid_config(w, r_cm / 100.0);
  const auto K = test::paper_camera(0.125);
  const auto poses = test::survey_poses(w, 3, 8);
  Fixture f;
  f.full = std::make_unique<VoxelGrid>(gc);
  (void)test::integrate_frames(*f.full, w, K, poses);
  f.before = std::make_unique<VoxelGrid>(gc);
  (void)test::integrate_frames(*f.before, w, K, {poses.begin(), poses.begin() + kUpdateFrame});
  f.after = std::make_unique<VoxelGrid>(*f.before);
  f.changed = test::integrate_frames(*f.after, w, K, {poses[kUpdateFrame]});
  for (std::size_t b = f.before->num_blocks(); b < f.after->num_blocks(); ++b)
    (void)f.before->get_or_allocate(f.after->block_key(static_cast<uint32_t>(b)));
  const auto Kr = test::paper_camera(0.25);
  const Pose& T = poses[kUpdateFrame];
  const Eigen::Matrix3d R = T.linear();
  for (int v = 0; v < Kr.height; ++v)
    for (int u = 0; u < Kr.width; ++u)
      f.rays.push_back({T.translation().cast<float>(),
                        (R * Kr.unproject(u, v)).normalized().cast<float>(), 5.0f});
  return cache.emplace(r_cm, std::move(f)).first->second;
}

MapScene make_scene(MapSceneRepresentation rep, bool cull = true, bool fast_build = true) {
  MapSceneConfig c;
  c.fast_build = fast_build;
  return make_map_scene(rep, c, cull);
}

void BM_MapSceneBuild(benchmark::State& state, MapSceneRepresentation rep, bool cull, bool fast) {
  const Fixture& f = fixture(static_cast<int>(state.range(0)));
  MapScene scene = make_scene(rep, cull, fast);
  for (auto _ : state)
    scene.build(*f.full);
  const MapSceneStats s = scene.stats();
  state.counters["voxels"] = static_cast<double>(s.occupied_voxels);
  state.counters["prims"] = static_cast<double>(s.primitives);
  state.counters["blocks"] = static_cast<double>(s.blocks_with_geometry);
}

// Each iteration applies frame 12's changes and then takes them back: two real updates of
// the same blocks. items_per_second is updates per second.
void BM_MapSceneUpdate(benchmark::State& state, MapSceneRepresentation rep, bool cull, bool fast) {
  const Fixture& f = fixture(static_cast<int>(state.range(0)));
  MapScene scene = make_scene(rep, cull, fast);
  scene.build(*f.before);
  std::size_t rebuilt = 0;
  for (auto _ : state) {
    scene.update(*f.after, f.changed);
    rebuilt += scene.stats().blocks_rebuilt_last_update;
    scene.update(*f.before, f.changed);
    rebuilt += scene.stats().blocks_rebuilt_last_update;
  }
  state.SetItemsProcessed(2 * static_cast<int64_t>(state.iterations()));
  state.counters["changed"] = static_cast<double>(f.changed.size());
  state.counters["rebuilt"] =
      static_cast<double>(rebuilt) / (2.0 * static_cast<double>(state.iterations()));
}

void BM_MapSceneRays(benchmark::State& state, MapSceneRepresentation rep, bool fast) {
  const Fixture& f = fixture(static_cast<int>(state.range(0)));
  MapScene scene = make_scene(rep, true, fast);
  scene.build(*f.full);
  std::vector<std::optional<MapHit>> hits(f.rays.size());
  for (auto _ : state) {
    scene.first_hits(f.rays, hits);
    benchmark::DoNotOptimize(hits.data());
  }
  state.SetItemsProcessed(static_cast<int64_t>(state.iterations() * f.rays.size()));
}

void BM_MapSceneRays_dda(benchmark::State& state) {
  const Fixture& f = fixture(static_cast<int>(state.range(0)));
  const VoxelGrid& g = *f.full;
  std::size_t n_hits = 0;
  for (auto _ : state) {
    GridAccessor acc(g);
    for (const MapRay& r : f.rays) {
      const Vec3d o = r.origin_W.cast<double>();
      traverse(o, o + r.t_max_m * r.dir_W.cast<double>(), g.inv_resolution(),
               [&](const VoxelKey& k) {
                 if (!acc.is_occupied(k)) return true;
                 ++n_hits;
                 return false;
               });
    }
  }
  benchmark::DoNotOptimize(n_hits);
  state.SetItemsProcessed(static_cast<int64_t>(state.iterations() * f.rays.size()));
}

// Occlusion of every occupied voxel from the camera position of frame 12.
void BM_MapSceneOcclusion(benchmark::State& state, MapSceneRepresentation rep, bool fast) {
  const Fixture& f = fixture(static_cast<int>(state.range(0)));
  MapScene scene = make_scene(rep, true, fast);
  scene.build(*f.full);
  std::vector<Vec3d> targets;
  f.full->for_each_known_voxel([&](const VoxelKey& k, VoxelState s) {
    if (is_occupied(s)) targets.push_back(f.full->center_of(k));
  });
  std::vector<uint8_t> out(targets.size());
  const Vec3d from = f.rays.front().origin_W.cast<double>();
  for (auto _ : state) {
    scene.occluded(from, targets, out);
    benchmark::DoNotOptimize(out.data());
  }
  state.SetItemsProcessed(static_cast<int64_t>(state.iterations() * targets.size()));
}

// Registered in a loop: BM_<Name>/<representation>/<r in cm>.
const bool kRegistered = [] {
  using R = MapSceneRepresentation;
  struct Impl {
    const char* name;
    R rep;
    bool cull;
    bool fast;
  };
  const Impl impls[] = {{"voxel_boxes", R::kVoxelBoxes, true, true},
                        {"voxel_boxes_hq", R::kVoxelBoxes, true, false},
                        {"block_masks", R::kBlockMasks, true, true},
                        {"brick_masks", R::kBrickMasks, true, true},
                        {"block_quads", R::kBlockQuads, true, true},
                        {"block_quads_hq", R::kBlockQuads, true, false},
                        {"block_quads_nocull", R::kBlockQuads, false, true}};
  auto reg = [](const std::string& name, auto fn) {
    // Wall time: Embree builds the scene on TBB's default arena (every core), and CPU time
    // would count the calling thread only.
    benchmark::RegisterBenchmark(name.c_str(), fn)
        ->Arg(20)
        ->Arg(10)
        ->UseRealTime()
        ->Unit(benchmark::kMicrosecond);
  };
  for (const Impl& i : impls) {
    const std::string n = i.name;
    reg("BM_MapSceneBuild/" + n,
        [i](benchmark::State& st) { BM_MapSceneBuild(st, i.rep, i.cull, i.fast); });
    reg("BM_MapSceneUpdate/" + n,
        [i](benchmark::State& st) { BM_MapSceneUpdate(st, i.rep, i.cull, i.fast); });
    if (!i.cull) continue;
    reg("BM_MapSceneRays/" + n, [i](benchmark::State& st) { BM_MapSceneRays(st, i.rep, i.fast); });
    reg("BM_MapSceneOcclusion/" + n,
        [i](benchmark::State& st) { BM_MapSceneOcclusion(st, i.rep, i.fast); });
  }
  reg("BM_MapSceneRays/dda", BM_MapSceneRays_dda);
  return true;
}();

}  // namespace
}  // namespace vsep
