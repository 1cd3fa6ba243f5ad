#include <gtest/gtest.h>

#include <algorithm>
#include <random>

#include "vsep/engine/planner/collision.hpp"

namespace vsep {
namespace {

// A 6 x 4 x 2 m room at r = 0.2 m, every voxel known: free, except the walls we add.
class CollisionTest : public ::testing::Test {
 protected:
  CollisionTest() : grid_(config()) {
    for (int32_t z = 0; z < 10; ++z)
      for (int32_t y = 0; y < 20; ++y)
        for (int32_t x = 0; x < 30; ++x)
          set({x, y, z}, false);
  }
  static GridConfig config() {
    GridConfig c;
    c.resolution_m = 0.2;
    c.bounds = {Vec3d(0, 0, 0), Vec3d(6, 4, 2)};
    return c;
  }
  void set(const VoxelKey& k, bool occupied) {
    const uint32_t b = grid_.get_or_allocate(block_of(k));
    grid_.set_log_odds(b, local_index(k), occupied ? 2.0f : -2.0f);
  }
  // A wall one voxel thick at x = 15 (3.0 .. 3.2 m), full height, with an optional door.
  void wall(bool door) {
    for (int32_t z = 0; z < 10; ++z)
      for (int32_t y = 0; y < 20; ++y) {
        const bool in_door = door && y >= 8 && y < 13 && z >= 2 && z < 8;  // 1.0 m wide, 1.2 m tall
        if (!in_door) set({15, y, z}, true);
      }
  }
  VoxelGrid grid_;
  CollisionConfig box_;  // 0.85 x 0.85 x 0.25
};

TEST_F(CollisionTest, FreeRoomIsFreeAndBoundsOfTheKnownSpaceBlock) {
  const CollisionChecker c(grid_, box_, Vec3d(1, 1, 1));
  EXPECT_TRUE(c.segment_free(Vec3d(1, 1, 1), Vec3d(5, 3, 1)));
  // The box reaching past the known room (x < 0 is unknown) collides.
  EXPECT_FALSE(c.segment_free(Vec3d(1, 1, 1), Vec3d(0.3, 1, 1)));
  // Exactly touching the boundary of the known region is fine: 0.425 + 0.425 = 0.85 → x = 0.425.
  EXPECT_TRUE(c.point_free(Vec3d(0.425, 2, 1)));
  EXPECT_FALSE(c.point_free(Vec3d(0.42, 2, 1)));
}

TEST_F(CollisionTest, ThinWallBlocksEveryCrossingDirection) {
  wall(false);
  const CollisionChecker c(grid_, box_, Vec3d(1, 1, 1));
  EXPECT_FALSE(c.segment_free(Vec3d(2, 2, 1), Vec3d(4, 2, 1)));
  EXPECT_FALSE(c.segment_free(Vec3d(2, 0.6, 0.5), Vec3d(4.5, 3.4, 1.6)));  // diagonal
  // Parallel to the wall: the box edge must keep its distance from the wall face at 3.0 m.
  EXPECT_TRUE(c.segment_free(Vec3d(2.5, 1, 1), Vec3d(2.5, 3, 1)));   // face at 2.925
  EXPECT_FALSE(c.segment_free(Vec3d(2.6, 1, 1), Vec3d(2.6, 3, 1)));  // face at 3.025
}

TEST_F(CollisionTest, NoPathThroughAClosedDoorButThroughAnOpenOne) {
  wall(true);
  const CollisionChecker open(grid_, box_, Vec3d(1, 1, 1));
  // Door: y in [1.6, 2.6], z in [0.4, 1.6]. Centre line y = 2.1, z = 1.0 clears it.
  EXPECT_TRUE(open.segment_free(Vec3d(2, 2.1, 1), Vec3d(4, 2.1, 1)));
  // Too close to the door frame.
  EXPECT_FALSE(open.segment_free(Vec3d(2, 1.9, 1), Vec3d(4, 1.9, 1)));
  // Close the door.
  for (int32_t z = 2; z < 8; ++z)
    for (int32_t y = 8; y < 13; ++y)
      set({15, y, z}, true);
  const CollisionChecker closed(grid_, box_, Vec3d(1, 1, 1));
  EXPECT_FALSE(closed.segment_free(Vec3d(2, 2.1, 1), Vec3d(4, 2.1, 1)));
}

TEST_F(CollisionTest, UnknownSpaceBlocks) {
  // Forget a column of voxels by building a grid without it.
  VoxelGrid g(config());
  for (int32_t z = 0; z < 10; ++z)
    for (int32_t y = 0; y < 20; ++y)
      for (int32_t x = 0; x < 30; ++x) {
        if (x == 20 && y == 10 && z == 5) continue;  // a single unknown voxel at (4.1, 2.1, 1.1)
        const VoxelKey k{x, y, z};
        g.set_log_odds(g.get_or_allocate(block_of(k)), local_index(k), -2.0f);
      }
  const CollisionChecker c(g, box_, Vec3d(1, 1, 1));
  EXPECT_FALSE(c.segment_free(Vec3d(3, 2.1, 1.1), Vec3d(5, 2.1, 1.1)));
  EXPECT_TRUE(c.segment_free(Vec3d(3, 1.0, 1.1), Vec3d(5, 1.0, 1.1)));
}

TEST_F(CollisionTest, TheRobotsOwnBoxIsExempt) {
  // An occupied voxel inside the robot's box does not trap it; elsewhere it blocks.
  set({5, 5, 5}, true);  // (1.1, 1.1, 1.1)
  const CollisionChecker here(grid_, box_, Vec3d(1.1, 1.1, 1.1));
  EXPECT_TRUE(here.segment_free(Vec3d(1.1, 1.1, 1.1), Vec3d(2.5, 1.1, 1.1)));
  const CollisionChecker elsewhere(grid_, box_, Vec3d(3, 3, 1));
  EXPECT_FALSE(elsewhere.segment_free(Vec3d(0.5, 1.1, 1.1), Vec3d(2.5, 1.1, 1.1)));
}

// The definition, voxel by voxel through VoxelGrid::state: a voxel that is not known free
// blocks unless it meets the robot's own box or the swept box only touches it.
bool reference_segment_free(const VoxelGrid& g, const Vec3d& half, const Vec3d& robot,
                            const Vec3d& a, const Vec3d& b) {
  const double r = g.resolution(), eps = 1e-9 * r;
  const Vec3d lo = a.cwiseMin(b) - half, hi = a.cwiseMax(b) + half;
  const VoxelKey k0 = g.key_of(lo + Vec3d::Constant(eps)), k1 = g.key_of(hi - Vec3d::Constant(eps));
  for (int32_t z = k0.z; z <= k1.z; ++z)
    for (int32_t y = k0.y; y <= k1.y; ++y)
      for (int32_t x = k0.x; x <= k1.x; ++x) {
        if (g.state(VoxelKey{x, y, z}) == VoxelState::kFree) continue;
        const Vec3d vmin = Vec3d(x, y, z) * r, vmax = vmin + Vec3d::Constant(r);
        if ((vmin.array() < (robot + half).array() - eps).all() &&
            (vmax.array() > (robot - half).array() + eps).all())
          continue;  // exempt
        // Does a + t (b - a), t in [0, 1], meet the box grown by half and shrunk by eps?
        const Vec3d blo = vmin - half + Vec3d::Constant(eps),
                    bhi = vmax + half - Vec3d::Constant(eps);
        double t_in = 0.0, t_out = 1.0;
        for (int i = 0; i < 3 && t_in <= t_out; ++i) {
          const double d = b[i] - a[i];
          if (d == 0.0) {
            if (a[i] < blo[i] || a[i] > bhi[i]) t_in = 2.0;
          } else {
            const double u = (blo[i] - a[i]) / d, v = (bhi[i] - a[i]) / d;
            t_in = std::max(t_in, std::min(u, v));
            t_out = std::min(t_out, std::max(u, v));
          }
        }
        if (t_in <= t_out) return false;
      }
  return true;
}

// Random rooms (known free, some occupied and some unknown voxels) and random edges, axis-
// aligned ones and ones ending on voxel faces and centres among them, for a box whose faces
// fall between voxel faces and one (0.4 x 0.4 x 0.2 m) whose faces land on them from those
// ends: segment_free, which reads a block's row of 8 voxels at a time, answers as the
// definition does. (The reference's geometry is the definition's, as collision.hpp states
// it; what it checks independently is which voxels are read and how they are classified.)
TEST(Collision, SegmentFreeAgreesWithTheVoxelByVoxelDefinition) {
  GridConfig gc;
  gc.resolution_m = 0.2;
  gc.bounds = {Vec3d(0, 0, 0), Vec3d(6, 4, 2)};
  std::mt19937_64 rng(21);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  int free_edges = 0, blocked_edges = 0;
  for (const double occupied_share : {0.002, 0.01, 0.04}) {
    VoxelGrid g(gc);
    for (int32_t z = 0; z < 10; ++z)
      for (int32_t y = 0; y < 20; ++y)
        for (int32_t x = 0; x < 30; ++x) {
          const double u = unit(rng);
          if (u < 0.03) continue;  // unknown
          const VoxelKey k{x, y, z};
          g.set_log_odds(g.get_or_allocate(block_of(k)), local_index(k),
                         u < 0.03 + occupied_share ? 2.0f : -2.0f);
        }
    for (const Vec3d& size : {Vec3d(0.5, 0.5, 0.25), Vec3d(0.4, 0.4, 0.2)}) {
      CollisionConfig box;
      box.box_size_m = size;
      const Vec3d half = 0.5 * box.box_size_m;
      for (int i = 0; i < 1500; ++i) {
        auto point = [&] {
          Vec3d p(6.0 * unit(rng), 4.0 * unit(rng), 2.0 * unit(rng));
          if (i % 4 == 0) p = (p / 0.1).array().round() * 0.1;  // on voxel faces and centres
          return p;
        };
        const Vec3d a = point();
        Vec3d b = a + 2.0 * (point() - a) * unit(rng) / 6.0;
        if (i % 5 == 1) b[i % 3] = a[i % 3];  // axis-aligned in one or two axes
        if (i % 7 == 2) b = Vec3d(a.x(), a.y(), b.z());
        const CollisionChecker checker(g, box, a);
        const bool expected = reference_segment_free(g, half, a, a, b);
        ASSERT_EQ(checker.segment_free(a, b), expected)
            << "share " << occupied_share << " box " << size.transpose() << " edge " << i;
        (expected ? free_edges : blocked_edges) += 1;
      }
    }
  }
  EXPECT_GT(free_edges, 500);
  EXPECT_GT(blocked_edges, 500);
}

}  // namespace
}  // namespace vsep
