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

class Generated : public ::testing::TestWithParam<int> {};

TEST_P(Generated, StartsFreeReachesAllFreeSpaceAndShowsEverySalientObject) {
  const sim::World w = generate(static_cast<uint64_t>(GetParam()));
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
    for (const Vec3d& p : candidates) {
      if ((p - c).head<2>().norm() < 0.8) continue;
      if (!w.scene().visible(p, p.cwiseMax(ob.min).cwiseMin(ob.max), 0.05)) continue;
      if (++tried > kMaxCandidates) break;
      const RenderedView view =
          camera.render(camera.T_W_C({p, std::atan2(c.y() - p.y(), c.x() - p.x())}), true);
      const int pixels = test::object_pixels(view, id, kSensorRange_m);
      best = std::max(best, pixels);
      if (best >= kMinPixels) break;
    }
    EXPECT_GE(best, kMinPixels) << w.object(id).name << " of gen_" << GetParam()
                                << " is not visible from a reachable pose";
  }
  std::printf("gen_%d: %.1f x %.1f x %.1f m, %zu objects, %zu salient, %zu free cells at %.2f m\n",
              GetParam(), w.bounds().size().x(), w.bounds().size().y(), w.bounds().size().z(),
              w.num_objects(), w.salient_objects().size(), free, start.z());
}

INSTANTIATE_TEST_SUITE_P(Seeds, Generated, ::testing::Range(1, kSeeds + 1));

}  // namespace
}  // namespace vsep
