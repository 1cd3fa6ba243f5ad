// Tree::nearest (blocks of 8 nodes, SSE2 or AVX2) against the plain scan it replaces, and
// truncate().

#include <gtest/gtest.h>

#include <cstdint>
#include <limits>
#include <random>
#include <vector>

#include "vsep/engine/planner/tree.hpp"

namespace vsep {
namespace {

/// The definition: the first node at the least squared distance, summed x, y, z in order.
int32_t scan_nearest(const Tree& tree, const Vec3d& p) {
  int32_t best = -1;
  double best_d2 = std::numeric_limits<double>::infinity();
  for (std::size_t i = 0; i < tree.size(); ++i) {
    const Vec3d& q = tree[i].state.position;
    const double dx = q.x() - p.x(), dy = q.y() - p.y(), dz = q.z() - p.z();
    const double d2 = dx * dx + dy * dy + dz * dz;
    if (d2 < best_d2) best_d2 = d2, best = static_cast<int32_t>(i);
  }
  return best;
}

Tree random_tree(std::size_t n, bool lattice, std::mt19937_64& rng) {
  std::uniform_real_distribution<double> u(-3.0, 3.0);
  std::uniform_int_distribution<int> k(-3, 3);
  auto point = [&] {
    return lattice ? Vec3d(0.5 * k(rng), 0.5 * k(rng), 0.5 * k(rng))
                   : Vec3d(u(rng), u(rng), u(rng));
  };
  Tree tree;
  tree.reset({point(), 0.0});
  for (std::size_t i = 1; i < n; ++i) {
    TreeNode node;
    node.state = {point(), 0.0};
    node.parent = 0;
    tree.add(node);
  }
  return tree;
}

// The AVX2 scan (on a CPU without AVX2, the SSE2 scan again), or SSE2.
class TreeScan : public ::testing::TestWithParam<bool> {
 protected:
  void SetUp() override { before_ = Tree::use_avx2(GetParam()); }
  void TearDown() override { Tree::use_avx2(before_); }
  bool before_ = false;
};

TEST_P(TreeScan, NearestIsTheFirstNodeAtTheLeastDistance) {
  std::mt19937_64 rng(11);
  std::uniform_real_distribution<double> u(-4.0, 4.0);
  std::uniform_int_distribution<int> k(-4, 4);
  int ties = 0;
  // Sizes around the blocks of 8 (partial blocks, one node past a block), and larger.
  for (std::size_t n = 1; n <= 70; ++n) {
    for (const bool lattice : {false, true}) {
      const Tree tree = random_tree(n, lattice, rng);
      for (int q = 0; q < 50; ++q) {
        // Lattice queries on a lattice tree make exact ties between nodes common.
        const Vec3d p = lattice ? Vec3d(0.25 * k(rng), 0.25 * k(rng), 0.25 * k(rng))
                                : Vec3d(u(rng), u(rng), u(rng));
        const int32_t expected = scan_nearest(tree, p);
        ASSERT_EQ(tree.nearest(p), expected) << "n " << n << " query " << q;
        int at_least = 0;
        const Vec3d d = tree[static_cast<std::size_t>(expected)].state.position - p;
        for (std::size_t i = 0; i < tree.size(); ++i)
          at_least += (tree[i].state.position - p).squaredNorm() == d.squaredNorm() ? 1 : 0;
        ties += at_least > 1 ? 1 : 0;
      }
    }
  }
  EXPECT_GT(ties, 100);  // the tie rule was exercised
  Tree empty;
  EXPECT_EQ(empty.nearest(Vec3d::Zero()), -1);
}

TEST_P(TreeScan, TruncateDropsTheLastNodesForNearestToo) {
  std::mt19937_64 rng(12);
  Tree tree = random_tree(20, false, rng);
  TreeNode far;
  far.state = {Vec3d(100.0, 0.0, 0.0), 0.0};
  far.parent = 0;
  const int32_t i = tree.add(far);
  EXPECT_EQ(tree.nearest(Vec3d(99.0, 0.0, 0.0)), i);
  tree.truncate(20);
  EXPECT_EQ(tree.size(), 20u);
  EXPECT_EQ(tree.nearest(Vec3d(99.0, 0.0, 0.0)), scan_nearest(tree, Vec3d(99.0, 0.0, 0.0)));
  EXPECT_NE(tree.nearest(Vec3d(99.0, 0.0, 0.0)), i);
  tree.truncate(25);  // no-op
  EXPECT_EQ(tree.size(), 20u);
}

INSTANTIATE_TEST_SUITE_P(Scans, TreeScan, ::testing::Bool(),
                         [](const ::testing::TestParamInfo<bool>& p) {
                           return p.param ? "avx2" : "sse2";
                         });

}  // namespace
}  // namespace vsep
