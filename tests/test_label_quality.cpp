// label_quality() (sim/metrics.hpp) on a hand-made map: which voxels count as labelled, the
// one-voxel neighbourhood of precision, and recall against the ground-truth keys.

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <vector>

#include "vsep/sim/metrics.hpp"

namespace vsep {
namespace {

constexpr double kRatioTolerance = 1e-12;  // the ratios are of small integers

GridConfig small_map() {
  GridConfig c;
  c.resolution_m = 0.2;
  c.bounds = {Vec3d(0, 0, 0), Vec3d(4, 4, 2)};
  return c;
}

/// Sets the saliency label of voxel k (allocating its block).
void label(VoxelGrid& g, const VoxelKey& k, SaliencyState s, float since) {
  const uint32_t b = g.get_or_allocate(block_of(k));
  g.set_saliency(b, local_index(k), 200.0f, s, since);
}

TEST(LabelQuality, CountsEverLabelledVoxelsAgainstTheGroundTruth) {
  VoxelGrid g(small_map());
  const float kNever = std::numeric_limits<float>::quiet_NaN();
  label(g, {5, 5, 5}, SaliencyState::kSalient, 1.0f);    // on a ground-truth voxel
  label(g, {6, 5, 5}, SaliencyState::kInhibited, 1.0f);  // next to one: counts as precise
  label(g, {5, 7, 5}, SaliencyState::kNormal, 2.0f);     // salient once, normal again
  label(g, {15, 15, 5}, SaliencyState::kSalient, 3.0f);  // far from every ground-truth voxel
  label(g, {5, 6, 6}, SaliencyState::kNormal, kNever);   // never salient: not labelled
  // Ground truth: (5,5,5), (5,6,5), (7,7,7), (10,10,5); the last was never seen.
  const std::vector<VoxelKey> gt = {{5, 5, 5}, {5, 6, 5}, {7, 7, 7}, {10, 10, 5}};
  const std::vector<uint32_t> nv = {3, 1, 2, 0};
  const LabelQuality q = label_quality(g, gt, nv);
  EXPECT_EQ(q.labelled, 4u);
  // (5,5,5) itself, (6,5,5) next to it, (5,7,5) next to (5,6,5); (15,15,5) is not.
  EXPECT_EQ(q.labelled_on_salient, 3u);
  EXPECT_NEAR(q.precision, 3.0 / 4.0, kRatioTolerance);
  // Only (5,5,5) of the ground truth is itself labelled.
  EXPECT_EQ(q.gt_labelled, 1u);
  EXPECT_NEAR(q.recall, 1.0 / 4.0, kRatioTolerance);
  EXPECT_EQ(q.gt_seen_labelled, 1u);
  EXPECT_NEAR(q.recall_seen, 1.0 / 3.0, kRatioTolerance);
}

TEST(LabelQuality, EmptyInputsGiveZeroNotNaN) {
  const VoxelGrid g(small_map());
  const LabelQuality q = label_quality(g, {}, {});
  EXPECT_EQ(q.labelled, 0u);
  EXPECT_EQ(q.precision, 0.0);
  EXPECT_EQ(q.recall, 0.0);
  EXPECT_EQ(q.recall_seen, 0.0);
}

}  // namespace
}  // namespace vsep
