#include <gtest/gtest.h>

#include "vsep/kernels/grid_accessor.hpp"
#include "vsep/kernels/voxel_grid.hpp"

namespace vsep {
namespace {

// Occupancy probability from one log-odds update in float.
constexpr float kProbabilityTolerance = 1e-6f;
// The clamped probability: sigmoid of the clamped float log-odds, after 22 float updates.
constexpr float kClampedProbabilityTolerance = 1e-5f;
// Bytes per voxel as documented in voxel_grid.hpp: quoted to two decimals.
constexpr double kDocumentedBytesRounding = 0.01;

GridConfig room_config() {
  GridConfig c;
  c.resolution_m = 0.2;
  c.bounds = {Vec3d(0, 0, 0), Vec3d(4, 2, 1)};
  c.margin_m = 0.4;
  return c;
}

TEST(VoxelKey, BlockAndLocalIndexRoundTripIncludingNegativeKeys) {
  for (int32_t x = -17; x <= 17; ++x) {
    for (int32_t y : {-9, -1, 0, 7, 8}) {
      for (int32_t z : {-8, -7, 0, 15}) {
        const VoxelKey k{x, y, z};
        EXPECT_EQ(voxel_of(block_of(k), local_index(k)), k);
      }
    }
  }
  EXPECT_EQ(block_of(VoxelKey{-1, -8, -9}), (BlockKey{-1, -1, -2}));
}

TEST(VoxelGrid, KeysAlignWithMultiplesOfTheResolution) {
  const VoxelGrid g(room_config());
  EXPECT_EQ(g.key_of(Vec3d(0.0, 0.0, 0.0)), (VoxelKey{0, 0, 0}));
  EXPECT_EQ(g.key_of(Vec3d(0.1999, 0.2, -0.0001)), (VoxelKey{0, 1, -1}));
  EXPECT_TRUE(g.center_of(VoxelKey{1, 2, 3}).isApprox(Vec3d(0.3, 0.5, 0.7)));
}

TEST(VoxelGrid, BoundsVoxelCountIsTheBoxVolumeOverRCubed) {
  const VoxelGrid g(room_config());
  EXPECT_EQ(g.voxels_in_bounds(), 20u * 10u * 5u);
  EXPECT_TRUE(g.in_bounds(VoxelKey{0, 0, 0}));
  EXPECT_TRUE(g.in_bounds(VoxelKey{19, 9, 4}));
  EXPECT_FALSE(g.in_bounds(VoxelKey{20, 9, 4}));
  EXPECT_FALSE(g.in_bounds(VoxelKey{-1, 0, 0}));
  EXPECT_TRUE(g.in_extent(VoxelKey{-2, -2, -2}));
  EXPECT_FALSE(g.in_extent(VoxelKey{-3, 0, 0}));
}

TEST(VoxelGrid, UpdatesMaintainCountsAndExploredFractionIncrementally) {
  VoxelGrid g(room_config());
  const VoxelKey k{3, 4, 2};
  const uint32_t b = g.get_or_allocate(block_of(k));
  const int i = local_index(k);
  EXPECT_EQ(g.state(k), VoxelState::kUnknown);
  EXPECT_FALSE(g.probability(k).has_value());

  EXPECT_FALSE(g.update_occupancy(b, i, /*hit=*/true));  // 0.65 < 0.7: not yet occupied
  EXPECT_EQ(g.state(k), VoxelState::kFree);
  EXPECT_NEAR(*g.probability(k), 0.65f, kProbabilityTolerance);
  EXPECT_EQ(g.counts_in_bounds().free, 1u);
  EXPECT_TRUE(g.update_occupancy(b, i, true));  // two hits: occupied
  EXPECT_EQ(g.state(k), VoxelState::kOccupiedNormal);
  EXPECT_EQ(g.counts_in_bounds().free, 0u);
  EXPECT_EQ(g.counts_in_bounds().occupied, 1u);
  EXPECT_DOUBLE_EQ(g.explored_fraction(), 1.0 / 1000.0);
  for (int n = 0; n < 20; ++n)
    (void)g.update_occupancy(b, i, true);
  EXPECT_NEAR(*g.probability(k), 0.97f, kClampedProbabilityTolerance);  // clamped
}

TEST(VoxelGrid, SalientIndexFollowsLabels) {
  VoxelGrid g(room_config());
  const VoxelKey a{1, 1, 1}, c{2, 1, 1};
  const uint32_t b = g.get_or_allocate(block_of(a));
  g.set_saliency(b, local_index(a), 200.f, SaliencyState::kSalient, 3.f);
  g.set_saliency(b, local_index(c), 210.f, SaliencyState::kSalient, 4.f);
  ASSERT_EQ(g.salient_voxels().size(), 2u);
  g.set_saliency(b, local_index(a), 90.f, SaliencyState::kInhibited, 3.f);
  ASSERT_EQ(g.salient_voxels().size(), 1u);
  EXPECT_EQ(g.salient_voxels()[0], c);
  EXPECT_EQ(g.counts_in_bounds().inhibited, 1u);
  EXPECT_EQ(g.counts_in_bounds().salient, 1u);
}

TEST(VoxelGrid, StateCountsCountStatesNotLabels) {
  // A labelled voxel that is free (or unknown) is not occupied-salient or -inhibited: the
  // state counts follow state(), the label counters count labels.
  VoxelGrid g(room_config());
  const VoxelKey a{1, 1, 1}, c{2, 1, 1}, d{3, 1, 1};
  const uint32_t b = g.get_or_allocate(block_of(a));
  g.set_log_odds(b, local_index(a), g.log_odds_max());  // occupied, salient
  g.set_saliency(b, local_index(a), 200.f, SaliencyState::kSalient, 0.f);
  g.set_log_odds(b, local_index(c), g.log_odds_min());  // free, labelled inhibited
  g.set_saliency(b, local_index(c), 90.f, SaliencyState::kInhibited, 0.f);
  g.set_saliency(b, local_index(d), 90.f, SaliencyState::kInhibited, 0.f);  // unknown, labelled
  const std::array<uint64_t, 5> n = g.state_counts_in_bounds();
  EXPECT_EQ(n[static_cast<int>(VoxelState::kOccupiedSalient)], 1u);
  EXPECT_EQ(n[static_cast<int>(VoxelState::kOccupiedInhibited)], 0u);
  EXPECT_EQ(n[static_cast<int>(VoxelState::kOccupiedNormal)], 0u);
  EXPECT_EQ(n[static_cast<int>(VoxelState::kFree)], 1u);
  EXPECT_EQ(n[static_cast<int>(VoxelState::kUnknown)], g.voxels_in_bounds() - 2);
  EXPECT_EQ(g.counts_in_bounds().inhibited, 2u);  // labels
  for (const VoxelKey& k : {a, c, d})
    EXPECT_EQ(n[static_cast<int>(g.state(k))] > 0, true);
}

TEST(GridAccessor, SeesBlocksAllocatedAfterACachedMiss) {
  VoxelGrid g(room_config());
  GridAccessor acc(g);
  const VoxelKey k{5, 5, 2};
  EXPECT_EQ(acc.state(k), VoxelState::kUnknown);
  const uint32_t b = g.get_or_allocate(block_of(k));
  (void)g.update_occupancy(b, local_index(k), false);
  EXPECT_EQ(acc.state(k), VoxelState::kFree);
  g.clear();
  EXPECT_EQ(acc.state(k), VoxelState::kUnknown);
}

// Regression: the accessor compared a generation that assignment copied from the source
// grid, so after `g = other` it kept a pointer into g's replaced storage.
TEST(GridAccessor, SeesTheNewContentAfterTheGridIsAssigned) {
  VoxelGrid g(room_config()), other(room_config());
  const VoxelKey a{1, 1, 1}, b{9, 1, 1};  // different blocks, same local index
  ASSERT_EQ(local_index(a), local_index(b));
  (void)g.update_occupancy(g.get_or_allocate(block_of(a)), local_index(a), false);
  const uint32_t ob = other.get_or_allocate(block_of(b));
  for (int i = 0; i < 3; ++i)
    (void)other.update_occupancy(ob, local_index(b), true);
  GridAccessor acc(g);
  ASSERT_EQ(acc.state(a), VoxelState::kFree);
  g = other;  // block 0 of g now holds other's block at b
  EXPECT_EQ(acc.state(a), VoxelState::kUnknown);
  EXPECT_EQ(acc.state(b), VoxelState::kOccupiedNormal);
  VoxelGrid moved = std::move(g);
  EXPECT_EQ(GridAccessor(moved).state(b), VoxelState::kOccupiedNormal);
  EXPECT_EQ(acc.state(b), VoxelState::kUnknown);  // g was moved from: empty, not stale
}

TEST(VoxelGrid, MemoryBytesGrowsWithBlocksAndBytesPerVoxelIsAsDocumented) {
  VoxelGrid g(room_config());
  const std::size_t empty = g.memory_bytes();
  for (int32_t x = 0; x < 3; ++x)
    (void)g.get_or_allocate(BlockKey{x, 0, 0});
  EXPECT_GE(g.memory_bytes() - empty, 3 * sizeof(VoxelBlock));
  const double per_voxel = static_cast<double>(VoxelGrid::bytes_per_block()) / kBlockVoxels;
  EXPECT_NEAR(per_voxel, 15.16, kDocumentedBytesRounding);  // the note in voxel_grid.hpp
}

TEST(GridConfig, RejectsBadResolutionAndBounds) {
  GridConfig c = room_config();
  for (double r : {0.0, -0.2, std::nan(""), 1e-5, 50.0}) {
    c.resolution_m = r;
    EXPECT_THROW(VoxelGrid{c}, std::invalid_argument) << r;
  }
  c = room_config();
  c.bounds.max.x() = c.bounds.min.x();
  EXPECT_THROW(VoxelGrid{c}, std::invalid_argument);
}

}  // namespace
}  // namespace vsep
