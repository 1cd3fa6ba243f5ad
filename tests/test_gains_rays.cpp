// Camera frustum and ray set: the frustum test, and the claim of ray_set.hpp that every
// direction in the field of view lies within R of a ray and that the rays reach every voxel
// centre in the frustum.

#include <gtest/gtest.h>

#include <cstdio>
#include <limits>
#include <numbers>
#include <random>
#include <vector>

#include "support/gain_reference.hpp"
#include "vsep/kernels/frustum.hpp"
#include "vsep/kernels/gains.hpp"
#include "vsep/kernels/ray_set.hpp"

namespace vsep {
namespace {

// The covering radius is the closed form asin(0.49 r / d_max), up to double rounding.
constexpr double kRadiusTolerance_rad = 1e-15;
// The ray rows use at most 25 % more rays than the ideal square lattice Omega / 2R^2.
constexpr double kMaxRayOverhead = 1.25;
// Points in the frustum lie in its bounding box up to double rounding.
constexpr double kBoxSlack_m = 1e-12;

Vec3d at_elevation(double azimuth_deg, double elevation_deg, double dist) {
  const double a = deg_to_rad(azimuth_deg), e = deg_to_rad(elevation_deg);
  return dist * Vec3d(std::cos(e) * std::cos(a), std::cos(e) * std::sin(a),
                      std::sin(e));  // body: x fwd, y left
}

TEST(Frustum, PitchedCameraSeesFromTenDegreesUpToFortyFiveDown) {
  const CameraModel cam = CameraModel::table_i();  // ±27.5° about a 17.5° downward axis
  const Frustum f(cam, State4{Vec3d(1, 2, 1.5), 0.0});
  const Vec3d o(1, 2, 1.5);
  EXPECT_TRUE(f.contains(o + at_elevation(0, -17.5, 2.0)));  // optical axis
  EXPECT_TRUE(f.contains(o + at_elevation(0, 9.5, 2.0)));
  EXPECT_FALSE(f.contains(o + at_elevation(0, 10.5, 2.0)));
  EXPECT_TRUE(f.contains(o + at_elevation(0, -44.5, 2.0)));
  EXPECT_FALSE(f.contains(o + at_elevation(0, -45.5, 2.0)));
  EXPECT_FALSE(f.contains(o + at_elevation(180, -17.5, 2.0)));  // behind
  EXPECT_FALSE(f.contains(o + at_elevation(0, -17.5, 4.51)));   // beyond d_max
  EXPECT_TRUE(f.contains(o + at_elevation(0, -17.5, 4.49)));
  EXPECT_FALSE(f.contains(o));
}

TEST(Frustum, HorizontalFieldOfViewFollowsTheYaw) {
  CameraModel cam = CameraModel::table_i();
  cam.pitch_down_rad = 0.0;
  const double yaw = deg_to_rad(90.0);
  const Frustum f(cam, State4{Vec3d::Zero(), yaw});
  EXPECT_TRUE(f.contains(at_elevation(90, 0, 3.0)));
  EXPECT_TRUE(f.contains(at_elevation(90 + 42, 0, 3.0)));
  EXPECT_FALSE(f.contains(at_elevation(90 + 43, 0, 3.0)));
  EXPECT_TRUE(f.contains(at_elevation(90 - 42, 0, 3.0)));
  EXPECT_FALSE(f.contains(at_elevation(0, 0, 3.0)));
}

TEST(Frustum, BoundingBoxContainsTheFrustum) {
  std::mt19937_64 rng(3);
  std::uniform_real_distribution<double> u(-5.0, 5.0), yaw(-std::numbers::pi, std::numbers::pi);
  for (const CameraModel& cam : {CameraModel::table_i(), CameraModel::sim_preset()}) {
    for (int trial = 0; trial < 20; ++trial) {
      const State4 xi{Vec3d(u(rng), u(rng), u(rng)), yaw(rng)};
      const Frustum f(cam, xi);
      const Aabb box = f.bounding_box();
      std::uniform_real_distribution<double> w(-cam.max_range_m, cam.max_range_m);
      int inside = 0;
      for (int i = 0; i < 20000; ++i) {
        const Vec3d p = xi.position + Vec3d(w(rng), w(rng), w(rng));
        if (!f.contains(p)) continue;
        ++inside;
        ASSERT_TRUE(box.expanded(kBoxSlack_m).contains(p));
      }
      EXPECT_GT(inside, 100);
    }
  }
}

// A ball that holds a point of the frustum may meet it (the test is conservative): balls
// around points inside, their centres up to a radius away.
TEST(Frustum, BallTestIsTrueForEveryBallHoldingAPointInside) {
  std::mt19937_64 rng(5);
  std::uniform_real_distribution<double> u(-5.0, 5.0), yaw(-std::numbers::pi, std::numbers::pi),
      unit(-1.0, 1.0), radius(0.0, 1.0);
  int tested = 0;
  for (const CameraModel& cam : {CameraModel::table_i(), CameraModel::sim_preset()}) {
    for (int trial = 0; trial < 20; ++trial) {
      const State4 xi{Vec3d(u(rng), u(rng), u(rng)), yaw(rng)};
      const Frustum f(cam, xi);
      std::uniform_real_distribution<double> w(-cam.max_range_m, cam.max_range_m);
      for (int i = 0; i < 5000; ++i) {
        const Vec3d p = xi.position + Vec3d(w(rng), w(rng), w(rng));
        if (!f.contains(p)) continue;
        const double r = radius(rng);
        const Vec3d off = Vec3d(unit(rng), unit(rng), unit(rng)).normalized() * r * 0.999;
        ASSERT_TRUE(f.may_intersect_ball(p + off, r)) << p.transpose() << " r " << r;
        ++tested;
      }
    }
  }
  EXPECT_GT(tested, 10000);
}

// The batch test: four balls at a time with AVX2 (skipped on a CPU without it), or two with
// SSE2; the scalar test for the rest.
class BallBatch : public ::testing::TestWithParam<bool> {
 protected:
  void SetUp() override {
    before_ = Frustum::use_avx2(GetParam());
    if (GetParam() && !Frustum::use_avx2(true)) GTEST_SKIP() << "this CPU has no AVX2";
  }
  void TearDown() override { Frustum::use_avx2(before_); }
  bool before_ = false;
};

// The same answers as the single test, on balls spread around the frustum's boundary (the
// side planes, the range sphere) and for every count around the lane widths.
TEST_P(BallBatch, KeepsExactlyTheBallsTheSingleTestKeeps) {
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> u(-5.0, 5.0), yaw(-std::numbers::pi, std::numbers::pi),
      radius(0.0, 0.6);
  std::size_t kept_total = 0, total = 0;
  for (const CameraModel& cam : {CameraModel::table_i(), CameraModel::sim_preset()}) {
    for (int trial = 0; trial < 40; ++trial) {
      const State4 xi{Vec3d(u(rng), u(rng), u(rng)), yaw(rng)};
      const Frustum f(cam, xi);
      // Centres in camera coordinates, up to 1.5 times the field of view and beyond the range.
      std::uniform_real_distribution<double> depth(-0.5, cam.max_range_m + 1.0), s(-1.5, 1.5);
      const double th = std::tan(0.5 * cam.fov_horizontal_rad),
                   tv = std::tan(0.5 * cam.fov_vertical_rad);
      for (const std::size_t n : {0, 1, 2, 3, 4, 5, 6, 7, 8, 9, 11, 13, 200}) {
        std::vector<double> x(n), y(n), z(n), r(n);
        for (std::size_t i = 0; i < n; ++i) {
          const double zc = depth(rng);
          const Vec3d c = xi.position + f.R_W_C() * Vec3d(s(rng) * th * zc, s(rng) * tv * zc, zc);
          x[i] = c.x(), y[i] = c.y(), z[i] = c.z(), r[i] = radius(rng);
        }
        if (n == 13) x[5] = std::numeric_limits<double>::quiet_NaN();  // never kept
        std::vector<uint32_t> want, got(n);
        for (std::size_t i = 0; i < n; ++i)
          if (f.may_intersect_ball(Vec3d(x[i], y[i], z[i]), r[i]))
            want.push_back(static_cast<uint32_t>(i));
        got.resize(f.may_intersect_balls(x.data(), y.data(), z.data(), r.data(), n, got.data()));
        ASSERT_EQ(got, want) << "n " << n << " trial " << trial;
        kept_total += want.size(), total += n;
      }
    }
  }
  // Both answers are common.
  EXPECT_GT(kept_total, total / 10);
  EXPECT_LT(kept_total, total * 9 / 10);
}

INSTANTIATE_TEST_SUITE_P(Lanes, BallBatch, ::testing::Bool(),
                         [](const ::testing::TestParamInfo<bool>& p) {
                           return p.param ? "avx2" : "sse2";
                         });

TEST(CameraModel, ValidationNamesTheField) {
  CameraModel c;
  c.fov_vertical_rad = 0.0;
  try {
    validate(c);
    FAIL();
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("fov_vertical_rad"), std::string::npos) << e.what();
  }
  c = {};
  c.max_range_m = std::nan("");
  EXPECT_THROW(validate(c), std::invalid_argument);
  c = {};
  c.fov_horizontal_rad = deg_to_rad(175.0);
  EXPECT_THROW(validate(c), std::invalid_argument);
  EXPECT_THROW(RaySet(CameraModel{}, 0.0), std::invalid_argument);
  EXPECT_THROW(RaySet(CameraModel{}, 3.0), std::invalid_argument);
}

/// Uniform random direction in the camera frame that lies in the field of view.
Vec3d random_fov_direction(const CameraModel& cam, std::mt19937_64& rng) {
  std::normal_distribution<double> n(0.0, 1.0);
  const double th = std::tan(0.5 * cam.fov_horizontal_rad),
               tv = std::tan(0.5 * cam.fov_vertical_rad);
  for (;;) {
    const Vec3d d = Vec3d(n(rng), n(rng), n(rng)).normalized();
    if (d.z() > 0.0 && std::abs(d.x()) <= th * d.z() && std::abs(d.y()) <= tv * d.z()) return d;
  }
}

struct RayCase {
  const char* name;
  CameraModel camera;
  double resolution_m;
};

class RaySetCoverage : public ::testing::TestWithParam<RayCase> {};

TEST_P(RaySetCoverage, EveryFieldOfViewDirectionIsWithinTheCoveringRadius) {
  const RayCase& c = GetParam();
  const RaySet rays(c.camera, c.resolution_m);
  const double R = rays.covering_radius_rad();
  EXPECT_NEAR(R, std::asin(0.49 * c.resolution_m / c.camera.max_range_m), kRadiusTolerance_rad);
  std::mt19937_64 rng(11);
  constexpr int kSamples = 20000;
  double worst = 0.0;
  for (int s = 0; s < kSamples; ++s) {
    const Vec3d d = random_fov_direction(c.camera, rng);
    double best_cos = -1.0;
    for (std::size_t i = 0; i < rays.size(); ++i)
      best_cos = std::max(best_cos, d.dot(rays.direction_C(i)));
    worst = std::max(worst, std::acos(std::min(1.0, best_cos)));
  }
  // Solid angle of the rectangular field of view: 4 asin(sin(a_h/2) sin(a_v/2)).
  const double omega = 4.0 * std::asin(std::sin(0.5 * c.camera.fov_horizontal_rad) *
                                       std::sin(0.5 * c.camera.fov_vertical_rad));
  const double ideal = omega / (2.0 * R * R);  // square lattice of spacing √2 R
  std::printf(
      "[%s] %zu rays in %zu rows (Ω / 2R² = %.0f), covering radius measured %.5f rad <= R = %.5f "
      "rad\n",
      c.name, rays.size(), rays.rows(), ideal, worst, R);
  EXPECT_LE(worst, R);
  EXPECT_LT(static_cast<double>(rays.size()), kMaxRayOverhead * ideal);  // the rows waste little
}

CameraModel no_pitch() {
  CameraModel c = CameraModel::table_i();
  c.pitch_down_rad = 0.0;
  return c;
}

INSTANTIATE_TEST_SUITE_P(
    Cameras, RaySetCoverage,
    ::testing::Values(RayCase{"table_i_r0.2", CameraModel::table_i(), 0.2},
                      RayCase{"table_i_r0.1", CameraModel::table_i(), 0.1},
                      RayCase{"sim_r0.4", CameraModel::sim_preset(), 0.4},
                      RayCase{"wide_r0.3", {deg_to_rad(120), deg_to_rad(150), 0.3, 3.0}, 0.3},
                      RayCase{"no_pitch_r0.2", no_pitch(), 0.2}),
    [](const auto& param_info) {
      std::string n = param_info.param.name;
      for (char& ch : n)
        if (ch == '.') ch = '_';
      return n;
    });

// In a map with nothing in it (all unknown, nothing blocks) the rays must reach exactly the
// voxels the exhaustive reference enumerates: every voxel centre in the frustum and in V^E.
TEST(RaySetCoverage, RaysReachEveryVoxelCentreInTheFrustumOfAnEmptyMap) {
  for (const double r : {0.2, 0.1}) {
    for (const CameraModel& cam : {CameraModel::table_i(), CameraModel::sim_preset()}) {
      GridConfig gc;
      gc.resolution_m = r;
      gc.bounds = {Vec3d(-7, -7, -4), Vec3d(7, 7, 4)};
      const VoxelGrid grid(gc);
      GainConfig config;
      config.camera = cam;
      config.resolution_m = r;
      const GainEvaluator eval(config);
      std::mt19937_64 rng(5);
      std::uniform_real_distribution<double> u(-1.0, 1.0), yaw(-std::numbers::pi, std::numbers::pi);
      const int trials = r < 0.15 ? 3 : 10;
      for (int t = 0; t < trials; ++t) {
        const State4 xi{Vec3d(u(rng), u(rng), u(rng)), yaw(rng)};
        const ExplorationCounts fast = eval.exploration_counts(grid, xi);
        const ExplorationCounts ref = test::reference_exploration_counts(grid, config, xi);
        ASSERT_EQ(fast.unknown, ref.unknown) << "r " << r << " trial " << t;
        EXPECT_EQ(fast.total(), fast.unknown);
        if (t == 0)
          std::printf("r = %.1f m, range %.1f m: %u voxel centres in the frustum, all reached\n", r,
                      cam.max_range_m, ref.unknown);
      }
    }
  }
}

}  // namespace
}  // namespace vsep
