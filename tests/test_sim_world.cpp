// Simulated world: tessellation of parts (sizes, uv orientation seen from outside), collision
// checks against an analytic reference, procedural textures.

#include <gtest/gtest.h>

#include <numbers>
#include <opencv2/core.hpp>
#include <random>

#include "vsep/sim/camera.hpp"
#include "vsep/sim/texture.hpp"
#include "vsep/sim/world.hpp"

namespace vsep::sim {
namespace {

// Part bounds from float vertices: exact up to float rounding at metre scale.
constexpr double kBoundsTolerance_m = 1e-6;
// Beyond the facet sag, the float ray-triangle hit distance rounds (t = 2.5 m).
constexpr double kFloatHitSlack_m = 1e-5;
// Summed per-channel standard deviation (grey levels) below which a pattern counts as uniform.
constexpr double kMinPatternSd = 0.5;
// A pattern value rounds to 8 bits: one grey level either way.
constexpr double kU8Rounding = 1.0;

/// 16 x 16 texture with a red top-left, green top-right, blue bottom-left, yellow
/// bottom-right quadrant (BGR).
cv::Mat quadrant_texture() {
  cv::Mat tex(16, 16, CV_8UC3);
  tex(cv::Rect(0, 0, 8, 8)).setTo(cv::Scalar(0, 0, 255));
  tex(cv::Rect(8, 0, 8, 8)).setTo(cv::Scalar(0, 255, 0));
  tex(cv::Rect(0, 8, 8, 8)).setTo(cv::Scalar(255, 0, 0));
  tex(cv::Rect(8, 8, 8, 8)).setTo(cv::Scalar(0, 255, 255));
  return tex;
}

PartSpec box_part(const Vec3d& centre, const Vec3d& size, double yaw = 0.0) {
  PartSpec p;
  p.kind = ShapeKind::kBox;
  p.size = size;
  p.T_W_P = body_pose({centre, yaw});
  return p;
}

TEST(Tessellate, PrimitivesHaveTheirSizes) {
  EXPECT_TRUE(part_bounds(box_part(Vec3d(1, 2, 3), Vec3d(0.4, 0.6, 0.8)))
                  .max.isApprox(Vec3d(1.2, 2.3, 3.4), kBoundsTolerance_m));
  PartSpec cyl;
  cyl.kind = ShapeKind::kCylinder;
  cyl.radius_m = 0.5;
  cyl.height_m = 2.0;
  cyl.segments = 64;
  const Aabb b = part_bounds(cyl);
  EXPECT_NEAR(b.max.x(), 0.5, kBoundsTolerance_m);
  EXPECT_NEAR(b.max.z(), 1.0, kBoundsTolerance_m);
  EXPECT_FALSE(check_part(cyl).has_value());
  PartSpec sphere = cyl;
  sphere.kind = ShapeKind::kSphere;
  EXPECT_NEAR(part_bounds(sphere).min.z(), -0.5, kBoundsTolerance_m);
  // A ray near the equator hits the tessellated sphere within the facet error: facets span
  // 2 pi / n in longitude and latitude, so they sag by at most r (1 - cos^2(pi / n)).
  const WorldScene scene({tessellate(sphere, 0)});
  WorldRay r;
  r.origin = Vec3f(-3, 0.01f, 0.01f);
  r.dir = Vec3f::UnitX();
  const double sag = 0.5 * (1 - std::pow(std::cos(std::numbers::pi / 64), 2));
  EXPECT_NEAR(scene.intersect(r).t, 2.5, sag + kFloatHitSlack_m);
}

TEST(Tessellate, EveryBoxFaceShowsItsTextureUprightFromOutside) {
  PartSpec box = box_part(Vec3d(0, 0, 1), Vec3d(1, 1, 1), 0.4);
  box.appearance.rgb = Vec3f::Ones();
  box.appearance.texture = quadrant_texture();
  const WorldScene scene({tessellate(box, 0)});
  // Look at each side face from 3 m outside along its normal, camera level: the top-left
  // quadrant of the image of the face must be red, the bottom-right yellow.
  RenderConfig flat;
  flat.ambient = 1.0f;
  flat.diffuse = 0.0f;
  const PinholeIntrinsics K = table_one_intrinsics().scaled(0.25);
  for (int face = 0; face < 4; ++face) {
    const double yaw = 0.4 + face * std::numbers::pi / 2;  // direction from the box to the camera
    const Vec3d cam = Vec3d(0, 0, 1) + 3.0 * Vec3d(std::cos(yaw), std::sin(yaw), 0);
    const Pose T_W_C = body_pose({cam, yaw + std::numbers::pi}) * camera_mount(0.0);
    const RenderedView view = render_rgbd(scene, K, T_W_C, flat);
    auto at = [&](double right, double up) {  // a point on the face, in its own right/up axes
      const Vec3d n(std::cos(yaw), std::sin(yaw), 0), r = Vec3d::UnitZ().cross(n);
      const Vec3d p =
          T_W_C.inverse() * (Vec3d(0, 0, 1) + 0.5 * n + right * r + up * Vec3d::UnitZ());
      return view.bgr.at<cv::Vec3b>(static_cast<int>(std::lround(K.fy * p.y() / p.z() + K.cy)),
                                    static_cast<int>(std::lround(K.fx * p.x() / p.z() + K.cx)));
    };
    EXPECT_EQ(at(-0.25, 0.25), cv::Vec3b(0, 0, 255)) << "face " << face << " top-left";
    EXPECT_EQ(at(0.25, 0.25), cv::Vec3b(0, 255, 0)) << "face " << face << " top-right";
    EXPECT_EQ(at(0.25, -0.25), cv::Vec3b(0, 255, 255)) << "face " << face << " bottom-right";
  }
}

TEST(Collision, BoxPartsCollideExactlyWhenTheBoxesOverlap) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> U(-1.5, 1.5);
  const PartSpec part = box_part(Vec3d(0.1, -0.2, 0.3), Vec3d(0.8, 0.5, 0.6));
  const Aabb solid = part_bounds(part);
  int collisions = 0;
  for (int i = 0; i < 2000; ++i) {
    const Aabb q =
        box_at(Vec3d(U(rng), U(rng), U(rng)), Vec3d(0.85, 0.85, 0.25) * (0.2 + std::abs(U(rng))));
    const bool expected =
        (q.max.array() > solid.min.array()).all() && (q.min.array() < solid.max.array()).all();
    EXPECT_EQ(part_collides(part, q), expected)
        << "query " << q.min.transpose() << " / " << q.max.transpose();
    collisions += expected;
  }
  std::printf("collision: %d of 2000 random boxes overlap the part, all classified exactly\n",
              collisions);
  EXPECT_GT(collisions, 100);
}

TEST(Collision, WorldIsFreeRespectsBoundsAndObjects) {
  SceneSpec s;
  s.bounds = {Vec3d(0, 0, 0), Vec3d(5, 5, 2)};
  s.objects.push_back({"pillar", false, {box_part(Vec3d(2.5, 2.5, 1), Vec3d(0.4, 0.4, 2))}});
  const World w(s);
  EXPECT_TRUE(w.is_free(Vec3d(1, 1, 1)));
  EXPECT_FALSE(w.is_free(Vec3d(2.0, 2.5, 1)));  // the box reaches x = 2.425 > 2.3
  EXPECT_TRUE(w.is_free(Vec3d(1.8, 2.5, 1)));   // ... and 2.225 < 2.3
  EXPECT_FALSE(w.is_free(Vec3d(0.3, 1, 1)));    // sticks out of the bounds
  EXPECT_EQ(w.colliding_object(box_at(Vec3d(2.5, 2.5, 1), Vec3d(0.1, 0.1, 0.1))),
            0u);  // inside the solid
}

TEST(Texture, PatternsAreDeterministicDistinctAndValidated) {
  for (const char* name : {"noise", "checker", "stripes", "gradient", "painting", "landscape",
                           "portrait", "warning", "prohibition", "fire"}) {
    PatternSpec s;
    s.pattern = *pattern_from_string(name);
    EXPECT_STREQ(to_string(s.pattern), name);
    s.width_px = 64;
    s.height_px = 48;
    s.seed = 5;
    const cv::Mat a = make_pattern(s), b = make_pattern(s);
    ASSERT_EQ(a.type(), CV_8UC3);
    EXPECT_EQ(a.cols, 64);
    EXPECT_EQ(a.rows, 48);
    EXPECT_EQ(cv::norm(a, b, cv::NORM_INF), 0.0) << name;
    cv::Scalar mean, sd;
    cv::meanStdDev(a, mean, sd);
    EXPECT_GT(sd[0] + sd[1] + sd[2], kMinPatternSd) << name << " is uniform";
  }
  PatternSpec p;
  p.pattern = Pattern::kPainting;
  p.seed = 1;
  const cv::Mat one = make_pattern(p);
  p.seed = 2;
  EXPECT_GT(cv::norm(one, make_pattern(p), cv::NORM_L1), 0.0);
  // Walls are low contrast: the noise pattern stays within its amplitude of the base colour.
  PatternSpec wall;
  wall.colours = {Vec3f(0.8f, 0.8f, 0.8f)};
  wall.amplitude = 0.05;
  double lo = 0, hi = 0;
  cv::minMaxLoc(make_pattern(wall).reshape(1), &lo, &hi);
  EXPECT_GE(lo, 0.8 * 255 * 0.95 - kU8Rounding);
  EXPECT_LE(hi, 0.8 * 255 * 1.05 + kU8Rounding);
  PatternSpec bad;
  bad.width_px = 0;
  EXPECT_THROW((void)make_pattern(bad), std::invalid_argument);
  EXPECT_FALSE(pattern_from_string("plaid").has_value());
}

}  // namespace
}  // namespace vsep::sim
