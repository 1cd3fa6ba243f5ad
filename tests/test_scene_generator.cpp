// The scene generator (io/scene_generator.hpp): the same options give the same file; bad
// options are refused; and on 40 seeds every generated scene loads, starts in free space,
// has no free pocket the robot cannot reach from its start (a flood fill of the collision
// box over a 0.1 m lattice), and shows every salient object to a reachable pose.

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <deque>
#include <numbers>
#include <stdexcept>
#include <string>

#include "support/sim_frames.hpp"
#include "vsep/io/scene_file.hpp"
#include "vsep/io/scene_generator.hpp"
#include "vsep/sim/camera.hpp"

namespace vsep {
namespace {

constexpr int kSeeds = 40;
constexpr double kLattice_m = 0.1;      // flood-fill step, below the collision box's 0.25 m
constexpr double kSensorRange_m = 6.0;  // sim.yaml's d_max^sensor
constexpr int kMinPixels = 20;          // "visible": this many pixels at 160 x 90
constexpr int kMaxCandidates = 80;      // reachable poses tried per object, nearest first

sim::World generate(uint64_t seed) {
  io::SceneGeneratorOptions o;
  o.seed = seed;
  return sim::World(io::parse_scene(io::generate_scene_yaml(o), "gen.yaml"));
}

TEST(SceneGenerator, TheSameSeedGivesTheSameFileAndOtherSeedsOthers) {
  io::SceneGeneratorOptions o;
  o.seed = 7;
  const std::string a = io::generate_scene_yaml(o);
  EXPECT_EQ(a, io::generate_scene_yaml(o));
  o.seed = 8;
  EXPECT_NE(a, io::generate_scene_yaml(o));
  EXPECT_NE(a.find("name: gen_7\n"), std::string::npos);
}

TEST(SceneGenerator, RefusesOptionsTheLayoutCannotHold) {
  io::SceneGeneratorOptions o;
  o.length_m = {12.0, 9.0};  // reversed
  EXPECT_THROW((void)io::generate_scene_yaml(o), std::invalid_argument);
  o = {};
  o.door_width_m = {1.0, 1.2};  // narrower than the collision box and two coarse voxels
  EXPECT_THROW((void)io::generate_scene_yaml(o), std::invalid_argument);
  o = {};
  o.width_m = {3.0, 4.0};  // no room beside the corridor
  EXPECT_THROW((void)io::generate_scene_yaml(o), std::invalid_argument);
  o = {};
  o.salient_objects = {5, 60};
  EXPECT_THROW((void)io::generate_scene_yaml(o), std::invalid_argument);
}

/// Free cells (the collision box fits) of the lattice at height z, and which of them the
/// flood fill from `start` reaches with 4-neighbour steps.
struct Flood {
  int nx = 0, ny = 0;
  std::vector<uint8_t> free, reached;
  [[nodiscard]] Vec3d at(const Aabb& b, int i, int j, double z) const {
    return {b.min.x() + kLattice_m * (i + 0.5), b.min.y() + kLattice_m * (j + 0.5), z};
  }
};

Flood flood(const sim::World& w, const Vec3d& start) {
  const Aabb& b = w.bounds();
  Flood f;
  f.nx = static_cast<int>(b.size().x() / kLattice_m);
  f.ny = static_cast<int>(b.size().y() / kLattice_m);
  f.free.assign(static_cast<std::size_t>(f.nx * f.ny), 0);
  f.reached = f.free;
  for (int j = 0; j < f.ny; ++j)
    for (int i = 0; i < f.nx; ++i)
      f.free[static_cast<std::size_t>(i + f.nx * j)] = w.is_free(f.at(b, i, j, start.z()));
  const int si = static_cast<int>((start.x() - b.min.x()) / kLattice_m);
  const int sj = static_cast<int>((start.y() - b.min.y()) / kLattice_m);
  std::deque<std::pair<int, int>> queue;
  // The cell holding the start may be just outside free space (the start is only checked at
  // its exact position): begin at its free neighbours as well.
  for (int dj = -1; dj <= 1; ++dj)
    for (int di = -1; di <= 1; ++di) {
      const int i = si + di, j = sj + dj;
      if (i < 0 || j < 0 || i >= f.nx || j >= f.ny) continue;
      const auto k = static_cast<std::size_t>(i + f.nx * j);
      if (f.free[k] && !f.reached[k]) {
        f.reached[k] = 1;
        queue.emplace_back(i, j);
      }
    }
  while (!queue.empty()) {
    const auto [i, j] = queue.front();
    queue.pop_front();
    constexpr int kSteps[4][2] = {{1, 0}, {-1, 0}, {0, 1}, {0, -1}};
    for (const auto& d : kSteps) {
      const int a = i + d[0], c = j + d[1];
      if (a < 0 || c < 0 || a >= f.nx || c >= f.ny) continue;
      const auto k = static_cast<std::size_t>(a + f.nx * c);
      if (!f.free[k] || f.reached[k]) continue;
      f.reached[k] = 1;
      queue.emplace_back(a, c);
    }
  }
  return f;
}

/// The start is free, the flood fill reaches every free cell at the start's height, and every
/// salient object shows kMinPixels to a reachable pose.
void check_scene(const sim::World& w, const std::string& label) {
  const Vec3d start = w.start().position;
  ASSERT_TRUE(w.is_free(start));
  ASSERT_FALSE(w.salient_objects().empty());

  const Flood f = flood(w, start);
  std::size_t free = 0, reached = 0;
  std::vector<Vec3d> reachable;
  for (int j = 0; j < f.ny; ++j)
    for (int i = 0; i < f.nx; ++i) {
      const auto k = static_cast<std::size_t>(i + f.nx * j);
      free += f.free[k];
      reached += f.reached[k];
      if (f.reached[k] && i % 5 == 0 && j % 5 == 0)
        reachable.push_back(f.at(w.bounds(), i, j, start.z()));
    }
  EXPECT_EQ(reached, free) << "free cells the collision box cannot reach from the start";
  ASSERT_GT(reachable.size(), 20u);

  sim::CameraConfig cc;
  cc.render_scale = 0.125;  // 160 x 90
  const sim::SimCamera camera(w, cc);
  for (const uint32_t id : w.salient_objects()) {
    const Aabb& ob = w.object_bounds(id);
    const Vec3d c = ob.center();
    std::vector<Vec3d> candidates = reachable;
    std::sort(candidates.begin(), candidates.end(),
              [&](const Vec3d& p, const Vec3d& q) { return (p - c).norm() < (q - c).norm(); });
    int best = 0, tried = 0;
    for (Vec3d p : candidates) {
      if ((p - c).head<2>().norm() < 0.8) continue;
      // Climb to the object's height where the column above p is free (a warehouse's signs
      // hang higher than the camera's upper field of view reaches from nearby).
      const double z = std::clamp(c.z(), start.z(), w.bounds().max.z() - 0.3);
      bool climb = true;
      for (double h = start.z(); h < z && climb; h += 0.1)
        climb = w.is_free({p.x(), p.y(), h});
      if (climb && w.is_free({p.x(), p.y(), z})) p.z() = z;
      if (!w.scene().visible(p, p.cwiseMax(ob.min).cwiseMin(ob.max), 0.05)) continue;
      if (++tried > kMaxCandidates) break;
      const RenderedView view =
          camera.render(camera.T_W_C({p, std::atan2(c.y() - p.y(), c.x() - p.x())}), true);
      const int pixels = test::object_pixels(view, id, kSensorRange_m);
      best = std::max(best, pixels);
      if (best >= kMinPixels) break;
    }
    EXPECT_GE(best, kMinPixels) << w.object(id).name << " of " << label
                                << " is not visible from a reachable pose";
  }
  std::printf("%s: %.1f x %.1f x %.1f m, %zu objects, %zu salient, %zu free cells at %.2f m\n",
              label.c_str(), w.bounds().size().x(), w.bounds().size().y(), w.bounds().size().z(),
              w.num_objects(), w.salient_objects().size(), free, start.z());
}

class Generated : public ::testing::TestWithParam<int> {};

TEST_P(Generated, StartsFreeReachesAllFreeSpaceAndShowsEverySalientObject) {
  check_scene(generate(static_cast<uint64_t>(GetParam())), "gen_" + std::to_string(GetParam()));
}

INSTANTIATE_TEST_SUITE_P(Seeds, Generated, ::testing::Range(1, kSeeds + 1));

// Warehouses (issue 24): the same checks on 30 x 20 x 5 m (one hall) for seeds 1-4 and on
// 60 x 40 x 5 m (fire walls with doors) for seed 1.
TEST(Warehouse, TheSameSeedGivesTheSameFileAndBadOptionsAreRefused) {
  io::WarehouseOptions o;
  o.seed = 2;
  const std::string a = io::generate_warehouse_yaml(o);
  EXPECT_EQ(a, io::generate_warehouse_yaml(o));
  EXPECT_NE(a.find("name: warehouse_30x20x5_2\n"), std::string::npos);
  o.seed = 3;
  EXPECT_NE(a, io::generate_warehouse_yaml(o));
  o = {};
  o.aisle_min_m = 1.2;  // narrower than the collision box and two coarse voxels
  EXPECT_THROW((void)io::generate_warehouse_yaml(o), std::invalid_argument);
  o = {};
  o.length_m = 8.0;  // no room for a rack between the perimeter aisles
  EXPECT_THROW((void)io::generate_warehouse_yaml(o), std::invalid_argument);
  o = {};
  o.rack_headroom_m = 4.0;  // racks lower than 2 m in a 5 m hall
  EXPECT_THROW((void)io::generate_warehouse_yaml(o), std::invalid_argument);
}

sim::World warehouse(double length, double width, uint64_t seed) {
  io::WarehouseOptions o;
  o.length_m = length;
  o.width_m = width;
  o.seed = seed;
  return sim::World(io::parse_scene(io::generate_warehouse_yaml(o), "warehouse.yaml"));
}

class Warehouses : public ::testing::TestWithParam<int> {};

TEST_P(Warehouses, StartsFreeReachesAllFreeSpaceAndShowsEverySalientObject) {
  check_scene(warehouse(30.0, 20.0, static_cast<uint64_t>(GetParam())),
              "warehouse 30 x 20 seed " + std::to_string(GetParam()));
}

INSTANTIATE_TEST_SUITE_P(Seeds, Warehouses, ::testing::Range(1, 5));

TEST(Warehouse, TwoHallsWithDoorsAreReachableAndShowEverySalientObject) {
  const sim::World w = warehouse(60.0, 40.0, 1);
  std::size_t fire_walls = 0;
  for (std::size_t i = 0; i < w.num_objects(); ++i)
    fire_walls += w.object(i).name.rfind("firewall_", 0) == 0 ? 1 : 0;
  EXPECT_GE(fire_walls, 3u) << "a fire wall with a door and its lintel";
  check_scene(w, "warehouse 60 x 40 seed 1");
}

}  // namespace
}  // namespace vsep
