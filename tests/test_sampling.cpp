#include <gtest/gtest.h>

#include <cmath>

#include "vsep/engine/planner/sampling.hpp"

namespace vsep {
namespace {

// Samples may sit on the boundary up to the rounding of the focal-distance sum.
constexpr double kContainsTolerance_m = 1e-9;
// 200000 uniform samples: the sample mean is within a few standard errors (~2e-3 m) of the centre.
constexpr double kMeanOffsetTolerance_m = 0.01;
// The farthest of 200000 samples along the major axis reaches at least this fraction of a.
constexpr double kMinTipReach = 0.99;
// Measured vs predicted shell fraction (~0.1): several binomial standard errors at n = 200000.
constexpr double kShellFractionTolerance = 0.005;
// Degenerate spheroid: samples lie on the focal segment up to double rounding.
constexpr double kSegmentTolerance_m = 1e-12;

TEST(ProlateSpheroid, SamplesStayInsideAndCoverIt) {
  const Vec3d f0(1, 2, 1), f1(4, 3, 1.5);
  const double focal = (f1 - f0).norm();
  const double d = 1.4 * focal;
  const ProlateSpheroid V(f0, f1, d);
  Rng rng(42);
  constexpr int kSamples = 200000;
  int near_boundary = 0;
  double max_along = 0.0;
  Vec3d mean = Vec3d::Zero();
  const Vec3d u = (f1 - f0) / focal;
  for (int i = 0; i < kSamples; ++i) {
    const Vec3d p = V.sample(rng);
    ASSERT_TRUE(V.contains(p, kContainsTolerance_m)) << i;
    const double s = (p - f0).norm() + (p - f1).norm();
    if (s > 0.98 * d) ++near_boundary;
    max_along = std::max(max_along, std::abs((p - V.center()).dot(u)));
    mean += p;
  }
  mean /= kSamples;
  // Uniform: the mean is the centre, the tips are reached, and the shell s in [0.98 d, d]
  // holds the fraction of the volume predicted for a uniform density.
  EXPECT_LT((mean - V.center()).norm(), kMeanOffsetTolerance_m);
  EXPECT_GT(max_along, kMinTipReach * V.semi_major());
  // Volume of {s <= k d} is the spheroid with a' = k a, b' = sqrt(a'^2 - c^2).
  const double a = V.semi_major(), c = 0.5 * focal;
  auto vol = [&](double k) {
    const double ak = k * a;
    return ak * (ak * ak - c * c);
  };
  const double expected = 1.0 - vol(0.98) / vol(1.0);
  const double measured = static_cast<double>(near_boundary) / kSamples;
  EXPECT_NEAR(measured, expected, kShellFractionTolerance) << "shell fraction";
}

TEST(ProlateSpheroid, DegeneratesToTheSegment) {
  const Vec3d f0(0, 0, 0), f1(2, 0, 0);
  const ProlateSpheroid V(f0, f1, 2.0);
  Rng rng(1);
  for (int i = 0; i < 1000; ++i) {
    const Vec3d p = V.sample(rng);
    EXPECT_NEAR(p.y(), 0.0, kSegmentTolerance_m);
    EXPECT_NEAR(p.z(), 0.0, kSegmentTolerance_m);
    EXPECT_GE(p.x(), -kSegmentTolerance_m);
    EXPECT_LE(p.x(), 2.0 + kSegmentTolerance_m);
  }
}

TEST(Rng, IsDeterministicForASeed) {
  Rng a(7), b(7), c(8);
  for (int i = 0; i < 100; ++i) {
    const double x = a.uniform();
    EXPECT_EQ(x, b.uniform());
    EXPECT_GE(x, 0.0);
    EXPECT_LT(x, 1.0);
  }
  EXPECT_NE(a.uniform(), c.uniform());
}

}  // namespace
}  // namespace vsep
