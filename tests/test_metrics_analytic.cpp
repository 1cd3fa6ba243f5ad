// The evaluation metrics (engine/sim/metrics.hpp) on analytic scenes whose answers are
// counted by hand (issue 28): before this, N_V was checked only against the same
// count_views() that produced it, and the reachable and observable volumes had no test.
//   - a box room with a poster: the ground-truth salient voxels of the poster, and N_V per
//     voxel from camera states chosen so that the poster is plainly in view, behind, out of
//     range, or half hidden by a pillar (the hidden half found by a slab test written here,
//     not by Embree);
//   - a room split by a wall with a door, and a sealed crate: the reachable voxels;
//   - an L-shaped corridor: the reachable voxels, and the observable ones bounded by them.

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <numbers>
#include <set>
#include <vector>

#include "vsep/engine/config.hpp"
#include "vsep/sim/metrics.hpp"
#include "vsep/sim/mission.hpp"
#include "vsep/sim/world.hpp"

namespace vsep {
namespace {

using sim::ObjectSpec;
using sim::PartSpec;
using sim::SceneSpec;
using sim::ShapeKind;

ObjectSpec box(const char* name, const Vec3d& lo, const Vec3d& hi) {
  PartSpec p;
  p.kind = ShapeKind::kBox;
  p.T_W_P = Pose::Identity();
  p.T_W_P.translation() = 0.5 * (lo + hi);
  p.size = hi - lo;
  return {name, false, {p}};
}

/// A poster on the plane x = x0 facing -x, spanning y in [y0, y1] and z in [z0, z1].
ObjectSpec poster_facing_minus_x(double x0, double y0, double y1, double z0, double z1) {
  PartSpec p;
  p.kind = ShapeKind::kQuad;
  Eigen::Matrix3d R;  // part x (width) -> world -y, part y (height) -> +z, normal +z -> -x
  R.col(0) = Vec3d(0, -1, 0);
  R.col(1) = Vec3d(0, 0, 1);
  R.col(2) = Vec3d(-1, 0, 0);
  p.T_W_P = Pose::Identity();
  p.T_W_P.linear() = R;
  p.T_W_P.translation() = Vec3d(x0, 0.5 * (y0 + y1), 0.5 * (z0 + z1));
  p.size = Vec3d(y1 - y0, z1 - z0, 0.0);
  return {"poster", true, {p}};
}

/// Floor, ceiling and four walls 0.1 m thick just outside `b`.
void add_shell(SceneSpec& s, const Aabb& b) {
  const Vec3d lo = b.min, hi = b.max;
  const double t = 0.1;
  s.objects.push_back(
      box("floor", {lo.x() - t, lo.y() - t, lo.z() - t}, {hi.x() + t, hi.y() + t, lo.z()}));
  s.objects.push_back(
      box("ceiling", {lo.x() - t, lo.y() - t, hi.z()}, {hi.x() + t, hi.y() + t, hi.z() + t}));
  s.objects.push_back(box("wall_w", {lo.x() - t, lo.y(), lo.z()}, {lo.x(), hi.y(), hi.z()}));
  s.objects.push_back(box("wall_e", {hi.x(), lo.y(), lo.z()}, {hi.x() + t, hi.y(), hi.z()}));
  s.objects.push_back(box("wall_s", {lo.x(), lo.y() - t, lo.z()}, {hi.x(), lo.y(), hi.z()}));
  s.objects.push_back(box("wall_n", {lo.x(), hi.y(), lo.z()}, {hi.x(), hi.y() + t, hi.z()}));
}

/// Whether the segment a -> b meets the box [lo, hi] (slab test).
bool segment_hits_box(const Vec3d& a, const Vec3d& b, const Vec3d& lo, const Vec3d& hi) {
  double t0 = 0.0, t1 = 1.0;
  for (int i = 0; i < 3; ++i) {
    const double d = b[i] - a[i];
    if (std::abs(d) < 1e-12) {
      if (a[i] < lo[i] || a[i] > hi[i]) return false;
      continue;
    }
    double ta = (lo[i] - a[i]) / d, tb = (hi[i] - a[i]) / d;
    if (ta > tb) std::swap(ta, tb);
    t0 = std::max(t0, ta);
    t1 = std::min(t1, tb);
    if (t0 > t1) return false;
  }
  return true;
}

constexpr double kR = 0.2;  // m

SceneSpec poster_room(bool with_pillar) {
  SceneSpec s;
  s.name = "poster_room";
  s.bounds = {Vec3d(0, 0, 0), Vec3d(6, 5, 2.5)};
  s.start = {Vec3d(1, 1, 1), 0.0};
  add_shell(s, s.bounds);
  // Off the voxel grid on every side, so that no edge lies on a voxel face.
  s.objects.push_back(poster_facing_minus_x(5.99, 3.05, 4.15, 0.85, 1.75));
  if (with_pillar) s.objects.push_back(box("pillar", {4.0, 3.0, 0.0}, {4.2, 3.6, 2.5}));
  return s;
}

TEST(MetricsAnalytic, ThePostersGroundTruthVoxelsAreTheCellsItCrosses) {
  const sim::World world(poster_room(false));
  // x = 5.99 m lies in cell 29 (5.8-6.0); y 3.05-4.15 m in cells 15-20; z 0.85-1.75 m in 4-8.
  std::vector<VoxelKey> want;
  for (int32_t y = 15; y <= 20; ++y)
    for (int32_t z = 4; z <= 8; ++z)
      want.push_back({29, y, z});
  std::sort(want.begin(), want.end());
  EXPECT_EQ(ground_truth_salient_voxels(world, kR), want);
}

TEST(MetricsAnalytic, ViewsPerVoxelCountedByHand) {
  const CameraModel camera = CameraModel::table_i();  // 85 x 55 deg, 17.5 deg down, 4.5 m
  // In front of the poster, 2.9 m from it, looking at it (+x): the poster spans +-11 deg
  // across and -8 to +8 deg up and down, inside the FoV (+-42.5 deg, -45 to +10 deg).
  const State4 facing{Vec3d(3.0, 3.6, 1.3), 0.0};
  const State4 away{Vec3d(3.0, 3.6, 1.3), std::numbers::pi};  // the poster behind the camera
  const State4 far{Vec3d(0.5, 3.6, 1.3), 0.0};                // 5.4 m away: beyond d_max^planner
  const std::vector<State4> frames{facing, away, facing, far, facing};
  {
    const sim::World world(poster_room(false));
    const std::vector<VoxelKey> gt = ground_truth_salient_voxels(world, kR);
    ASSERT_EQ(gt.size(), 30u);
    const std::vector<uint32_t> nv = count_views(world, gt, kR, frames, camera);
    for (std::size_t i = 0; i < gt.size(); ++i)
      EXPECT_EQ(nv[i], 3u) << "voxel " << gt[i].x << " " << gt[i].y << " " << gt[i].z;
  }
  {
    // A pillar between the camera and the poster's lower-y half: a voxel is seen in the
    // three facing frames if the segment from the camera to its centre misses the pillar.
    const sim::World world(poster_room(true));
    const std::vector<VoxelKey> gt = ground_truth_salient_voxels(world, kR);
    ASSERT_EQ(gt.size(), 30u);
    const std::vector<uint32_t> nv = count_views(world, gt, kR, frames, camera);
    int hidden = 0;
    for (std::size_t i = 0; i < gt.size(); ++i) {
      const Vec3d c((gt[i].x + 0.5) * kR, (gt[i].y + 0.5) * kR, (gt[i].z + 0.5) * kR);
      const bool blocked =
          segment_hits_box(facing.position, c, Vec3d(4.0, 3.0, 0.0), Vec3d(4.2, 3.6, 2.5));
      hidden += blocked ? 1 : 0;
      EXPECT_EQ(nv[i], blocked ? 0u : 3u)
          << "voxel " << gt[i].x << " " << gt[i].y << " " << gt[i].z;
    }
    EXPECT_EQ(hidden, 15);  // cells y 15-17 (centres 3.1-3.5 m) of all five rows
  }
}

constexpr double kRr = 0.5;  // m: the reachability scenes

GridConfig grid_of(const SceneSpec& s) {
  GridConfig c;
  c.resolution_m = kRr;
  c.bounds = s.bounds;
  return c;
}

TEST(MetricsAnalytic, ReachableVoxelsThroughADoorAndNotIntoASealedCrate) {
  // 6 x 4 x 2 m at 0.5 m: 12 x 8 x 4 = 384 voxels. A wall at x 2.9-3.1 (between the centres
  // 2.75 and 3.25) with a door at y 1.5-2.5 (the centres 1.75 and 2.25), full height; a
  // sealed crate over the centres x, y in {1.25, 1.75}, z in {0.25, 0.75}: 8 voxels.
  auto scene = [](bool door_open) {
    SceneSpec s;
    s.name = "two_rooms";
    s.bounds = {Vec3d(0, 0, 0), Vec3d(6, 4, 2)};
    s.start = {Vec3d(0.75, 0.75, 1.25), 0.0};
    add_shell(s, s.bounds);
    s.objects.push_back(box("wall_a", {2.9, 0.0, 0.0}, {3.1, 1.5, 2.0}));
    s.objects.push_back(box("wall_b", {2.9, 2.5, 0.0}, {3.1, 4.0, 2.0}));
    if (!door_open) s.objects.push_back(box("door", {2.9, 1.5, 0.0}, {3.1, 2.5, 2.0}));
    s.objects.push_back(box("crate", {0.9, 0.9, -0.1}, {2.1, 2.1, 1.1}));
    return s;
  };
  for (const bool open : {true, false}) {
    const SceneSpec s = scene(open);
    const sim::World world(s);
    const VoxelGrid grid(grid_of(s));
    const std::vector<VoxelKey> r = reachable_voxels(world, grid, s.start.position);
    // Open: all but the crate's 8. Closed: the west room only, 6 x 8 x 4 = 192, less the crate.
    EXPECT_EQ(r.size(), open ? 384u - 8u : 192u - 8u) << (open ? "door open" : "door closed");
    const std::set<VoxelKey> in(r.begin(), r.end());
    EXPECT_FALSE(in.count({2, 2, 0})) << "inside the crate";
    EXPECT_EQ(in.count({11, 7, 3}) > 0, open) << "the east room's far corner";
    EXPECT_TRUE(std::is_sorted(r.begin(), r.end()));
  }
}

TEST(MetricsAnalytic, TheLShapedCorridorIsReachableAndBoundsWhatIsObservable) {
  // 6 x 6 x 2 m with the square x, y in [2, 6] solid: the free space is an L.
  SceneSpec s;
  s.name = "l_corridor";
  s.bounds = {Vec3d(0, 0, 0), Vec3d(6, 6, 2)};
  s.start = {Vec3d(1.0, 1.0, 1.0), 0.0};
  add_shell(s, s.bounds);
  s.objects.push_back(box("block", {2.0, 2.0, 0.0}, {6.0, 6.0, 2.0}));
  const sim::World world(s);
  const VoxelGrid grid(grid_of(s));
  // 12 x 12 x 4 = 576 voxels, of which 8 x 8 x 4 = 256 have their centre in the block.
  const std::vector<VoxelKey> reach = reachable_voxels(world, grid, s.start.position);
  ASSERT_EQ(reach.size(), 576u - 256u);
  const std::set<VoxelKey> reachable(reach.begin(), reach.end());
  for (const VoxelKey& k : reach)
    EXPECT_FALSE(k.x >= 4 && k.y >= 4) << "a voxel of the block: " << k.x << " " << k.y;

  // Observable: what a camera in the L can perceive. It can only be the L's voxels and the
  // block's face voxels next to them (a depth return marks the voxel of the surface); nothing
  // two or more voxels deep in the block. And the camera lattice covers the L.
  MissionConfig mission;
  mission.engine.map.resolution_m = kRr;
  const std::vector<VoxelKey> obs = observable_voxels(world, mission);
  std::size_t free_seen = 0;
  for (const VoxelKey& k : obs) {
    const bool in_l = reachable.count(k) > 0;
    const bool face = (k.x == 4 && k.y >= 4) || (k.y == 4 && k.x >= 4);
    EXPECT_TRUE(in_l || face) << "observable but neither in the L nor on its walls: " << k.x << " "
                              << k.y << " " << k.z;
    free_seen += in_l ? 1 : 0;
  }
  std::printf(
      "[ analytic ] L corridor: %zu reachable voxels, %zu observable (%zu of them in the L)\n",
      reach.size(), obs.size(), free_seen);
  // In this plain geometry the lattice sees all of it: the 320 voxels of the L and the
  // block's 15 face voxels per layer (x = 4 or y = 4, the corner once) x 4 layers.
  EXPECT_EQ(free_seen, reach.size());
  EXPECT_EQ(obs.size(), reach.size() + 60u);
}

}  // namespace
}  // namespace vsep
