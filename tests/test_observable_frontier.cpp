// The observable-volume estimate (sim/metrics.hpp, issue 24): the frontier-driven method must
// give the union of the exhaustive one, which scans every lattice view (to 0.05 %), while
// scanning far fewer views.
//   - a generated room scene and a small warehouse, the latter also on one thread (the same
//     union for any thread count);
//   - the repository's six scenes with the presets their studies use (sim.yaml for the
//     rooms, table1.yaml for the arena and the machine shop, and sim.yaml for those two too).
// All label slow: the exhaustive reference takes seconds per scene.

#include <gtest/gtest.h>
#include <tbb/task_arena.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <iterator>
#include <stdexcept>
#include <string>
#include <vector>

#include "support/test_paths.hpp"
#include "vsep/io/mission_config.hpp"
#include "vsep/io/scene_file.hpp"
#include "vsep/io/scene_generator.hpp"
#include "vsep/sim/metrics.hpp"
#include "vsep/sim/world.hpp"

namespace vsep {
namespace {

using Method = ObservableConfig::Method;

struct Estimate {
  std::vector<VoxelKey> voxels;
  ObservableStats stats;
  double seconds = 0.0;
};

Estimate estimate(const sim::World& world, const MissionConfig& mission, Method method) {
  ObservableConfig oc;
  oc.method = method;
  Estimate e;
  const auto t0 = std::chrono::steady_clock::now();
  e.voxels = observable_voxels(world, mission, oc, &e.stats);
  e.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return e;
}

void expect_same_union(const sim::World& world, const MissionConfig& mission,
                       const std::string& what) {
  const Estimate ref = estimate(world, mission, Method::kExhaustive);
  const Estimate fast = estimate(world, mission, Method::kFrontier);
  std::printf(
      "[ observable ] %s: %zu voxels; exhaustive %zu views %.2f s; frontier %zu views (%.1f %%) "
      "in %d rounds, %.2f s\n",
      what.c_str(), ref.voxels.size(), ref.stats.views_scanned, ref.seconds,
      fast.stats.views_scanned,
      100.0 * static_cast<double>(fast.stats.views_scanned) /
          static_cast<double>(std::max<std::size_t>(1, ref.stats.views_scanned)),
      fast.stats.rounds, fast.seconds);
  EXPECT_EQ(ref.stats.views, ref.stats.views_scanned) << what;
  EXPECT_EQ(fast.stats.views, ref.stats.views) << what;
  EXPECT_LE(fast.stats.views_scanned, ref.stats.views_scanned) << what;
  ASSERT_FALSE(ref.voxels.empty()) << what;
  // The frontier method scans a subset of the views, so its union is a subset. It can miss a
  // voxel that a ray of the exhaustive scans reached through a crack between two triangles
  // (Embree's intersection is not watertight: one missed voxel of the machine shop lies wholly
  // inside a machine) or through a gap the 15 sampled sight lines miss:
  // docs/kernels/observable_volume.md. At most 0.05 % of the voxels (the issue allows 0.5 %).
  EXPECT_TRUE(
      std::includes(ref.voxels.begin(), ref.voxels.end(), fast.voxels.begin(), fast.voxels.end()))
      << what << ": the frontier method knows a voxel no view knows";
  std::vector<VoxelKey> missed;
  std::set_difference(ref.voxels.begin(), ref.voxels.end(), fast.voxels.begin(), fast.voxels.end(),
                      std::back_inserter(missed));
  const double r = mission.engine.map.resolution_m;
  for (const VoxelKey& k : missed) {
    const Vec3d lo(k.x * r, k.y * r, k.z * r);
    const Aabb cube{lo, lo + Vec3d::Constant(r)};
    const auto hit = world.colliding_object(cube);
    std::printf("[ observable ] %s: missed voxel %d %d %d, %s%s\n", what.c_str(), k.x, k.y, k.z,
                hit ? ("meets " + world.object(*hit).name).c_str() : "in free space",
                world.inside_solid(cube) ? ", wholly inside a solid" : "");
  }
  EXPECT_LE(static_cast<double>(missed.size()), 5e-4 * static_cast<double>(ref.voxels.size()))
      << what << ": " << missed.size() << " of " << ref.voxels.size() << " voxels missed";
}

MissionConfig preset(const char* file) {
  return io::load_mission_config(test::data_path(std::string("configs/") + file));
}

sim::World scene(const char* name) {
  return sim::World(io::load_scene(test::data_path(std::string("scenes/") + name + ".yaml")));
}

/// A 16 x 12 x 4 m warehouse (one hall, a narrower perimeter aisle).
sim::World small_warehouse() {
  io::WarehouseOptions o;
  o.length_m = 16.0;
  o.width_m = 12.0;
  o.height_m = 4.0;
  o.perimeter_m = 2.6;
  return sim::World(io::parse_scene(io::generate_warehouse_yaml(o), "wh.yaml"));
}

TEST(ObservableFrontier, AGeneratedSceneGivesTheExhaustiveUnion) {
  io::SceneGeneratorOptions o;
  o.seed = 3;
  const sim::World world(io::parse_scene(io::generate_scene_yaml(o), "gen_3.yaml"));
  expect_same_union(world, preset("sim.yaml"), "gen_3, sim.yaml");
}

TEST(ObservableFrontier, ASmallWarehouseGivesTheExhaustiveUnion) {
  const sim::World world = small_warehouse();
  expect_same_union(world, preset("sim.yaml"), "warehouse 16 x 12 x 4, sim.yaml");
}

TEST(ObservableFrontier, OneThreadGivesTheSameUnionAsAll) {
  const sim::World world = small_warehouse();
  const MissionConfig mission = preset("sim.yaml");
  const std::vector<VoxelKey> all = observable_voxels(world, mission);
  std::vector<VoxelKey> one;
  tbb::task_arena(1).execute([&] { one = observable_voxels(world, mission); });
  EXPECT_EQ(one.size(), all.size());
  EXPECT_TRUE(one == all);
}

TEST(ObservableFrontier, RefusesYawsItCannotTrack) {
  const sim::World world(scene("e_x"));
  ObservableConfig oc;
  oc.yaws = 9;
  EXPECT_THROW((void)observable_voxels(world, preset("sim.yaml"), oc), std::invalid_argument);
}

class SixScenes : public ::testing::TestWithParam<std::pair<const char*, const char*>> {};

TEST_P(SixScenes, TheFrontierMethodGivesTheExhaustiveUnion) {
  const auto [name, config] = GetParam();
  expect_same_union(scene(name), preset(config), std::string(name) + ", " + config);
}

INSTANTIATE_TEST_SUITE_P(
    Presets, SixScenes,
    ::testing::Values(std::pair{"e_low", "sim.yaml"}, std::pair{"e_medium", "sim.yaml"},
                      std::pair{"e_high", "sim.yaml"}, std::pair{"e_x", "sim.yaml"},
                      std::pair{"arena", "sim.yaml"}, std::pair{"machine_shop", "sim.yaml"},
                      std::pair{"arena", "table1.yaml"}, std::pair{"machine_shop", "table1.yaml"}),
    [](const auto& p) {
      std::string s = std::string(p.param.first) + "_" + p.param.second;
      for (char& c : s)
        if (c == '.') c = '_';
      return s;
    });

}  // namespace
}  // namespace vsep
