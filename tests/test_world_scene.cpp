// WorldScene: Embree closest hits against a brute-force ray-triangle reference, occlusion
// and visibility queries, texture sampling, validation.

#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "vsep/sim/world_scene.hpp"

namespace vsep {
namespace {

// Embree works in float: hits agree with the double reference to this many metres at the
// distances used here (< 20 m).
constexpr double kHitTolerance_m = 2e-4;
// Hit normals and bilinear texture samples in float: relative rounding (isApprox).
constexpr float kFloatTolerance = 1e-6f;

WorldMesh box_mesh(const Vec3f& lo, const Vec3f& hi, uint32_t id) {
  WorldMesh m;
  for (int i = 0; i < 8; ++i)
    m.vertices_W.emplace_back(i & 1 ? hi.x() : lo.x(), i & 2 ? hi.y() : lo.y(),
                              i & 4 ? hi.z() : lo.z());
  m.triangles = {{0, 1, 3}, {0, 3, 2}, {4, 6, 7}, {4, 7, 5}, {0, 4, 5}, {0, 5, 1},
                 {2, 3, 7}, {2, 7, 6}, {0, 2, 6}, {0, 6, 4}, {1, 5, 7}, {1, 7, 3}};
  m.object_id = id;
  return m;
}

/// Moeller-Trumbore in double: ray parameter of the hit, or infinity.
double reference_hit(const Vec3d& o, const Vec3d& d, const Vec3d& a, const Vec3d& b,
                     const Vec3d& c) {
  const Vec3d e1 = b - a, e2 = c - a, p = d.cross(e2);
  const double det = e1.dot(p);
  if (std::abs(det) < 1e-14) return INFINITY;
  const Vec3d s = o - a;
  const double u = s.dot(p) / det;
  const Vec3d q = s.cross(e1);
  const double v = d.dot(q) / det;
  const double t = e2.dot(q) / det;
  if (u < 0 || v < 0 || u + v > 1 || t < 0) return INFINITY;
  return t;
}

TEST(WorldScene, HitsABoxAtTheAnalyticDistanceWithItsObjectIdAndNormal) {
  std::vector<WorldMesh> meshes;
  meshes.push_back(box_mesh({2, -1, -1}, {3, 1, 1}, 7));
  const WorldScene scene(std::move(meshes));
  EXPECT_EQ(scene.num_triangles(), 12u);
  EXPECT_TRUE(scene.bounds().min.isApprox(Vec3d(2, -1, -1)));

  WorldRay ray;
  ray.origin = Vec3f(0, 0.3f, -0.2f);
  ray.dir = Vec3f::UnitX();
  const WorldHit h = scene.intersect(ray);
  ASSERT_TRUE(h.hit());
  EXPECT_NEAR(h.t, 2.0, kHitTolerance_m);
  EXPECT_EQ(h.object, 7u);
  EXPECT_EQ(h.mesh, 0u);
  EXPECT_TRUE(h.normal_W.isApprox(-Vec3f::UnitX(), kFloatTolerance)) << h.normal_W.transpose();

  ray.dir = Vec3f(0, 0, 1);  // misses
  EXPECT_FALSE(scene.intersect(ray).hit());
  ray.dir = Vec3f::UnitX();
  ray.t_max = 1.5f;  // the box is beyond t_max
  EXPECT_FALSE(scene.intersect(ray).hit());
  // Unnormalised directions: t is in units of |d|.
  ray.t_max = INFINITY;
  ray.dir = Vec3f(2, 0, 0);
  EXPECT_NEAR(scene.intersect(ray).t, 1.0, kHitTolerance_m);
}

TEST(WorldScene, ClosestHitsMatchBruteForceOnRandomTriangles) {
  std::mt19937 rng(42);
  std::uniform_real_distribution<float> U(-3.0f, 3.0f);
  std::vector<WorldMesh> meshes(3);
  for (uint32_t m = 0; m < 3; ++m) {
    meshes[m].object_id = 10 + m;
    for (int t = 0; t < 40; ++t) {
      const Vec3f c(U(rng), U(rng), U(rng));
      for (int k = 0; k < 3; ++k)
        meshes[m].vertices_W.push_back(c + 0.4f * Vec3f(U(rng), U(rng), U(rng)));
      const auto b = static_cast<uint32_t>(3 * t);
      meshes[m].triangles.push_back({b, b + 1, b + 2});
    }
  }
  const std::vector<WorldMesh> copy = meshes;
  const WorldScene scene(std::move(meshes));

  std::vector<WorldRay> rays(2000);
  for (WorldRay& r : rays) {
    r.origin = Vec3f(U(rng), U(rng), U(rng)) * 2.0f;
    r.dir = Vec3f(U(rng), U(rng), U(rng)).normalized();
  }
  std::vector<WorldHit> batch(rays.size());
  scene.intersect(rays, batch, RayCoherence::kIncoherent);

  int hits = 0, mismatches = 0;
  double max_err = 0.0;
  for (std::size_t i = 0; i < rays.size(); ++i) {
    double best = INFINITY;
    uint32_t best_object = kNoHit;
    for (const WorldMesh& m : copy)
      for (const auto& t : m.triangles) {
        const double th =
            reference_hit(rays[i].origin.cast<double>(), rays[i].dir.cast<double>(),
                          m.vertices_W[t[0]].cast<double>(), m.vertices_W[t[1]].cast<double>(),
                          m.vertices_W[t[2]].cast<double>());
        if (th < best) {
          best = th;
          best_object = m.object_id;
        }
      }
    const WorldHit single = scene.intersect(rays[i]);
    EXPECT_EQ(single.hit(), batch[i].hit());
    EXPECT_EQ(single.t, batch[i].t);  // batched and single-ray queries agree exactly
    if (std::isinf(best) != !single.hit()) {
      ++mismatches;  // only acceptable for rays grazing an edge
      continue;
    }
    if (!single.hit()) continue;
    ++hits;
    max_err = std::max(max_err, std::abs(single.t - best));
    if (std::abs(single.t - best) < kHitTolerance_m) {
      EXPECT_EQ(single.object, best_object);
    }
  }
  std::printf(
      "random triangles: %d hits of %zu rays, max |t - t_ref| = %.2e m, hit/miss mismatches %d\n",
      hits, rays.size(), max_err, mismatches);
  EXPECT_GT(hits, 200);
  EXPECT_LE(mismatches, 2);
  EXPECT_LT(max_err, kHitTolerance_m);
}

TEST(WorldScene, OcclusionAndVisibilityAcrossAWall) {
  std::vector<WorldMesh> meshes;
  meshes.push_back(box_mesh({1.0f, -5, -5}, {1.1f, 5, 5}, 0));  // a wall at x = 1
  const WorldScene scene(std::move(meshes));
  EXPECT_FALSE(scene.visible(Vec3d(0, 0, 0), Vec3d(2, 0, 0)));  // behind the wall
  EXPECT_TRUE(scene.visible(Vec3d(0, 0, 0), Vec3d(0.9, 0.5, 0)));
  EXPECT_TRUE(scene.visible(Vec3d(0, 0, 0), Vec3d(1.0, 0.3, 0.2)));  // a point on the wall's face
  EXPECT_FALSE(scene.visible(Vec3d(0, 0, 0), Vec3d(1.05, 0, 0), 1e-3));  // inside the wall
  WorldRay r;
  r.dir = Vec3f::UnitX();
  EXPECT_TRUE(scene.occluded(r));
  r.t_max = 0.99f;
  EXPECT_FALSE(scene.occluded(r));
}

TEST(WorldScene, EmptySceneNeverHits) {
  const WorldScene scene({});
  EXPECT_FALSE(scene.intersect(WorldRay{}).hit());
  EXPECT_FALSE(scene.occluded(WorldRay{}));
  EXPECT_EQ(scene.num_triangles(), 0u);
}

TEST(WorldScene, RejectsInvalidMeshesNamingTheMeshAndField) {
  WorldMesh bad = box_mesh({0, 0, 0}, {1, 1, 1}, 0);
  bad.triangles.push_back({0, 1, 8});
  std::vector<WorldMesh> meshes = {box_mesh({0, 0, 0}, {1, 1, 1}, 0), bad};
  try {
    const WorldScene s(std::move(meshes));
    FAIL() << "expected std::invalid_argument";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("mesh 1"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("triangles"), std::string::npos) << e.what();
  }
  WorldMesh nan = box_mesh({0, 0, 0}, {1, 1, 1}, 0);
  nan.vertices_W[3].x() = NAN;
  EXPECT_THROW(WorldScene({nan}), std::invalid_argument);
  WorldMesh uv = box_mesh({0, 0, 0}, {1, 1, 1}, 0);
  uv.uv.resize(3);
  EXPECT_THROW(WorldScene({uv}), std::invalid_argument);
}

TEST(SampleTexture, TexelCentresAreExactAndRowZeroIsTheTop) {
  cv::Mat tex(2, 2, CV_8UC3);
  tex.at<cv::Vec3b>(0, 0) = {0, 0, 255};    // top-left red (BGR)
  tex.at<cv::Vec3b>(0, 1) = {0, 255, 0};    // top-right green
  tex.at<cv::Vec3b>(1, 0) = {255, 0, 0};    // bottom-left blue
  tex.at<cv::Vec3b>(1, 1) = {0, 255, 255};  // bottom-right yellow
  EXPECT_TRUE(sample_texture(tex, Vec2f(0.25f, 0.75f), false).isApprox(Vec3f(1, 0, 0)));
  EXPECT_TRUE(sample_texture(tex, Vec2f(0.75f, 0.75f), false).isApprox(Vec3f(0, 1, 0)));
  EXPECT_TRUE(sample_texture(tex, Vec2f(0.25f, 0.25f), false).isApprox(Vec3f(0, 0, 1)));
  EXPECT_TRUE(sample_texture(tex, Vec2f(0.75f, 0.25f), false).isApprox(Vec3f(1, 1, 0)));
  // Bilinear: the centre is the mean of the four texels.
  EXPECT_TRUE(sample_texture(tex, Vec2f(0.5f, 0.5f), false)
                  .isApprox(Vec3f(0.5f, 0.5f, 0.25f), kFloatTolerance));
  // Clamp keeps the edge texel; repeat wraps to the opposite edge.
  EXPECT_TRUE(sample_texture(tex, Vec2f(-3.0f, 0.75f), false).isApprox(Vec3f(1, 0, 0)));
  EXPECT_TRUE(sample_texture(tex, Vec2f(1.25f, 1.75f), true).isApprox(Vec3f(1, 0, 0)));
  EXPECT_TRUE(sample_texture(tex, Vec2f(0.0f, 0.75f), true)
                  .isApprox(Vec3f(0.5f, 0.5f, 0), kFloatTolerance));
}

}  // namespace
}  // namespace vsep
