// DDA traversal: analytic cases and a brute-force slab-test reference on random segments.

#include <gtest/gtest.h>

#include <cstdio>
#include <random>
#include <set>

#include "support/reference_dda.hpp"
#include "vsep/kernels/dda.hpp"

namespace vsep {
namespace {

std::vector<VoxelKey> walk(const Vec3d& a, const Vec3d& b, double r, bool* reached = nullptr) {
  std::vector<VoxelKey> keys;
  const bool ok = traverse(a, b, 1.0 / r, [&](const VoxelKey& k) {
    keys.push_back(k);
    return true;
  });
  if (reached) *reached = ok;
  return keys;
}

bool face_connected(const VoxelKey& p, const VoxelKey& q) {
  return std::abs(p.x - q.x) + std::abs(p.y - q.y) + std::abs(p.z - q.z) == 1;
}

// r = 0.25 is exact in binary, so coordinates on voxel faces below are exactly on them.
constexpr double kR = 0.25;

TEST(Dda, OneRayAlongAnAxisVisitsEveryVoxelOnce) {
  bool reached = false;
  const auto keys = walk(Vec3d(0.125, 0.125, 0.125), Vec3d(1.125, 0.125, 0.125), kR, &reached);
  ASSERT_EQ(keys.size(), 5u);
  for (int32_t i = 0; i < 5; ++i)
    EXPECT_EQ(keys[static_cast<std::size_t>(i)], (VoxelKey{i, 0, 0}));
  EXPECT_TRUE(reached);
}

TEST(Dda, NegativeDirectionAndNegativeKeys) {
  const auto keys = walk(Vec3d(0.1, -0.1, 0.3), Vec3d(-0.6, -0.1, 0.3), kR);
  ASSERT_EQ(keys.size(), 4u);
  EXPECT_EQ(keys.front(), (VoxelKey{0, -1, 1}));
  EXPECT_EQ(keys.back(), (VoxelKey{-3, -1, 1}));
}

TEST(Dda, ZeroLengthSegmentVisitsItsVoxelOnly) {
  bool reached = false;
  const auto keys = walk(Vec3d(0.3, 0.3, 0.3), Vec3d(0.3, 0.3, 0.3), kR, &reached);
  ASSERT_EQ(keys.size(), 1u);
  EXPECT_EQ(keys[0], (VoxelKey{1, 1, 1}));
  EXPECT_TRUE(reached);
}

TEST(Dda, RayAlongAVoxelBoundaryStaysInTheHalfOpenVoxelRow) {
  // y = z = 0.5 lies exactly on faces; [k r, (k + 1) r) puts the ray in row y = z = 2.
  const auto keys = walk(Vec3d(0.1, 0.5, 0.5), Vec3d(1.1, 0.5, 0.5), kR);
  ASSERT_EQ(keys.size(), 5u);
  for (int32_t i = 0; i < 5; ++i)
    EXPECT_EQ(keys[static_cast<std::size_t>(i)], (VoxelKey{i, 2, 2}));
}

TEST(Dda, EndpointExactlyOnAFaceEndsInTheVoxelBeyondIt) {
  // Moving +x and ending on the face x = 0.5: the end voxel is key 2 (its lower face).
  auto keys = walk(Vec3d(0.1, 0.1, 0.1), Vec3d(0.5, 0.1, 0.1), kR);
  ASSERT_EQ(keys.size(), 3u);
  EXPECT_EQ(keys.back(), (VoxelKey{2, 0, 0}));
  // Moving -x and ending on x = 0.25: the end voxel is key 1, which the ray passed through.
  keys = walk(Vec3d(0.6, 0.1, 0.1), Vec3d(0.25, 0.1, 0.1), kR);
  ASSERT_EQ(keys.size(), 2u);
  EXPECT_EQ(keys.front(), (VoxelKey{2, 0, 0}));
  EXPECT_EQ(keys.back(), (VoxelKey{1, 0, 0}));
}

TEST(Dda, StartExactlyOnAFaceMovingAwayStillVisitsTheStartVoxel) {
  const auto keys = walk(Vec3d(0.5, 0.1, 0.1), Vec3d(0.3, 0.1, 0.1), kR);
  ASSERT_EQ(keys.size(), 2u);
  EXPECT_EQ(keys[0], (VoxelKey{2, 0, 0}));
  EXPECT_EQ(keys[1], (VoxelKey{1, 0, 0}));
}

TEST(Dda, ThroughEdgesItStepsXBeforeYAndStaysFaceConnected) {
  // The diagonal y = x crosses the edges at (0.25, 0.25), (0.5, 0.5), (0.75, 0.75).
  const auto keys = walk(Vec3d(0.1, 0.1, 0.1), Vec3d(0.9, 0.9, 0.1), kR);
  const std::vector<VoxelKey> expected = {{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {2, 1, 0},
                                          {2, 2, 0}, {3, 2, 0}, {3, 3, 0}};
  EXPECT_EQ(keys, expected);
}

TEST(Dda, ThroughACornerItStepsXThenYThenZ) {
  const auto keys = walk(Vec3d(0.2, 0.2, 0.2), Vec3d(0.3, 0.3, 0.3), kR);
  const std::vector<VoxelKey> expected = {{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {1, 1, 1}};
  EXPECT_EQ(keys, expected);
}

TEST(Dda, VisitReturningFalseStopsTheWalk) {
  int n = 0;
  const bool reached = traverse(Vec3d(0.1, 0.1, 0.1), Vec3d(2.1, 0.1, 0.1), 1.0 / kR,
                                [&](const VoxelKey&) { return ++n < 3; });
  EXPECT_FALSE(reached);
  EXPECT_EQ(n, 3);
}

// Random segments against the slab-test reference. A voxel the segment overlaps for more
// than kMustVisitOverlap (metres) must be visited; a visited voxel must at least touch the
// segment within kTouchTolerance. In between (grazing an edge or corner) either is right.
// Segment generators: generic random ones, and ones with endpoints on a lattice of r/4 at
// r = 0.25 (exact in binary), which start, end and run on faces, edges and corners.
struct Segment {
  Vec3d a, b;
  double r;
};

Segment random_segment(std::mt19937_64& rng) {
  std::uniform_real_distribution<double> pos(-2.0, 2.0), len(0.0, 2.5), unit(-1.0, 1.0);
  std::uniform_int_distribution<int> pick(0, 3);
  const double r = pick(rng) == 0 ? 0.2 : 0.15;
  const Vec3d a(pos(rng), pos(rng), pos(rng));
  Vec3d dir(unit(rng), unit(rng), unit(rng));
  if (pick(rng) == 0) dir[pick(rng) % 3] = 0.0;  // parallel to a coordinate plane
  if (dir.norm() == 0.0) dir = Vec3d::UnitX();
  return {a, a + dir.normalized() * len(rng), r};
}

Segment lattice_segment(std::mt19937_64& rng) {
  std::uniform_int_distribution<int> q(-12, 12);
  auto p = [&]() -> Vec3d {
    const double x = q(rng), y = q(rng), z = q(rng);
    return Vec3d(x, y, z) * (kR / 4.0);
  };
  return {p(), p(), kR};
}

void check_against_reference(Segment (*make)(std::mt19937_64&), uint64_t seed) {
  constexpr double kMustVisitOverlap = 1e-9;
  constexpr double kTouchTolerance = 1e-12;
  constexpr int kSegments = 4000;
  std::mt19937_64 rng(seed);
  std::size_t checked = 0, visited_total = 0, graze = 0;
  for (int s = 0; s < kSegments; ++s) {
    const auto [a, b, r] = make(rng);

    bool reached = false;
    const std::vector<VoxelKey> keys = walk(a, b, r, &reached);
    ASSERT_TRUE(reached);
    ASSERT_EQ(keys.front(), key_of(a, 1.0 / r));
    ASSERT_EQ(keys.back(), key_of(b, 1.0 / r));
    for (std::size_t i = 1; i < keys.size(); ++i)
      ASSERT_TRUE(face_connected(keys[i - 1], keys[i])) << s;
    const std::set<VoxelKey> visited(keys.begin(), keys.end());
    ASSERT_EQ(visited.size(), keys.size()) << "a voxel was visited twice, segment " << s;

    const double length = (b - a).norm();
    const auto ref = test::crossed_voxels_reference(a, b, r);
    std::set<VoxelKey> touched;
    double last_enter = -1.0;
    for (const auto& c : ref) {
      const double overlap = (c.t_exit - c.t_enter) * length;
      if (overlap > kMustVisitOverlap && c.half_open) {
        EXPECT_TRUE(visited.count(c.key)) << "segment " << s << " misses a voxel it crosses";
      } else {
        ++graze;
      }
      if (c.t_exit - c.t_enter >= -kTouchTolerance) touched.insert(c.key);
    }
    for (const VoxelKey& k : keys) {
      EXPECT_TRUE(touched.count(k)) << "segment " << s << " visits a voxel it does not touch";
      // Visit order follows the segment: entry parameters never decrease.
      for (const auto& c : ref)
        if (c.key == k) {
          EXPECT_GE(c.t_enter, last_enter - kTouchTolerance);
          last_enter = c.t_enter;
        }
    }
    ++checked;
    visited_total += keys.size();
  }
  std::printf(
      "[ reference ] %zu segments, %zu voxels visited, %zu voxels only touched (face, edge or "
      "corner) left undecided\n",
      checked, visited_total, graze);
}

TEST(Dda, MatchesTheBruteForceSlabReferenceOnRandomSegments) {
  check_against_reference(random_segment, 20260101);
}

TEST(Dda, MatchesTheBruteForceSlabReferenceOnFaceAlignedSegments) {
  check_against_reference(lattice_segment, 20260102);
}

}  // namespace
}  // namespace vsep
