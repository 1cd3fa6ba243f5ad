// RGB-D rendering against analytic ground truth: depth of planes, pixel coverage of a box,
// texture placement, occlusion by a wall, the camera's range, noise statistics, determinism.

#include <gtest/gtest.h>
#include <tbb/task_arena.h>

#include <cmath>
#include <numbers>
#include <opencv2/core.hpp>

#include "vsep/sim/camera.hpp"
#include "vsep/sim/render.hpp"

namespace vsep {
namespace {

// Embree's float hits: z-depth within this of the double-precision plane intersection.
constexpr double kDepthTolerance_m = 1e-4;
// Box coverage is checked against the box shrunk and grown by this margin, which covers the
// float rounding of rays that graze the silhouette.
constexpr double kCoverageMargin_m = 1e-4;
// Noise statistics (mean, sd, dropout rate) are accepted within this many standard errors.
constexpr double kStandardErrors = 4.0;

WorldMesh box_mesh(const Vec3d& lo, const Vec3d& hi, uint32_t id) {
  WorldMesh m;
  for (int i = 0; i < 8; ++i)
    m.vertices_W.push_back(
        Vec3d(i & 1 ? hi.x() : lo.x(), i & 2 ? hi.y() : lo.y(), i & 4 ? hi.z() : lo.z())
            .cast<float>());
  m.triangles = {{0, 1, 3}, {0, 3, 2}, {4, 6, 7}, {4, 7, 5}, {0, 4, 5}, {0, 5, 1},
                 {2, 3, 7}, {2, 7, 6}, {0, 2, 6}, {0, 6, 4}, {1, 5, 7}, {1, 7, 3}};
  m.object_id = id;
  return m;
}

/// A textured quad with corners c - r - w, c + r - w, c + r + w, c - r + w (r, w half axes).
WorldMesh quad_mesh(const Vec3d& c, const Vec3d& r, const Vec3d& w, uint32_t id) {
  WorldMesh m;
  m.vertices_W = {(c - r - w).cast<float>(), (c + r - w).cast<float>(), (c + r + w).cast<float>(),
                  (c - r + w).cast<float>()};
  m.uv = {Vec2f(0, 0), Vec2f(1, 0), Vec2f(1, 1), Vec2f(0, 1)};
  m.triangles = {{0, 1, 2}, {0, 2, 3}};
  m.object_id = id;
  return m;
}

PinholeIntrinsics small_camera() {
  return table_one_intrinsics().scaled(0.25);
}  // 320 x 180

/// Camera at the origin of the world looking along +x, level (yaw 0, no pitch).
Pose looking_along_x(const Vec3d& p, double yaw = 0.0, double pitch_down = 0.0) {
  return body_pose({p, yaw}) * camera_mount(pitch_down);
}

TEST(Render, DepthOfAWallIsTheAnalyticZDepthEverywhere) {
  // A large wall at x = 3 (front face), seen from a yawed and pitched camera.
  std::vector<WorldMesh> meshes = {box_mesh({3, -50, -50}, {3.2, 50, 50}, 0)};
  const WorldScene scene(std::move(meshes));
  const PinholeIntrinsics K = small_camera();
  for (const auto& [yaw, pitch] :
       {std::pair{0.0, 0.0}, std::pair{0.3, 17.5 * std::numbers::pi / 180}}) {
    const Pose T_W_C = looking_along_x(Vec3d(0.2, 0.1, 1.0), yaw, pitch);
    const RenderedView view = render_rgbd(scene, K, T_W_C, RenderConfig{});
    // Plane x = 3 in the camera frame: n_C . X = 3 - t_x with n_C = R^T e_x; a pixel's ray
    // X = z (u', v', 1) meets it at z = (3 - t_x) / (n_C . (u', v', 1)).
    const Vec3d n_C = T_W_C.linear().transpose() * Vec3d::UnitX();
    const double c = 3.0 - T_W_C.translation().x();
    double max_err = 0.0;
    for (int v = 0; v < K.height; ++v)
      for (int u = 0; u < K.width; ++u) {
        const double z = c / n_C.dot(K.unproject(u, v));
        max_err = std::max(max_err, std::abs(view.depth_m.at<float>(v, u) - z));
      }
    std::printf(
        "wall at x = 3, yaw %.2f rad, pitch %.3f rad: max |z - z_analytic| = %.2e m over %d "
        "pixels\n",
        yaw, pitch, max_err, K.width * K.height);
    EXPECT_LT(max_err, kDepthTolerance_m);
  }
}

TEST(Render, ABoxCoversExactlyThePixelsWhoseRaysHitIt) {
  const Vec3d lo(2.5, -0.4, 0.6), hi(3.1, 0.3, 1.3);
  const WorldScene scene({box_mesh(lo, hi, 5)});
  const PinholeIntrinsics K = small_camera();
  const Pose T_W_C = looking_along_x(Vec3d(0, 0, 1.0), 0.1, 0.2);
  const RenderedView view =
      render_rgbd(scene, K, T_W_C, RenderConfig{}, 0, /*with_object_ids=*/true);

  auto slab_hit = [&](const Vec3d& o, const Vec3d& d, double margin) {
    double t0 = 0.0, t1 = INFINITY;
    for (int a = 0; a < 3; ++a) {
      double ta = (lo[a] - margin - o[a]) / d[a], tb = (hi[a] + margin - o[a]) / d[a];
      if (ta > tb) std::swap(ta, tb);
      t0 = std::max(t0, ta);
      t1 = std::min(t1, tb);
    }
    return t0 <= t1;
  };
  int covered = 0, must = 0, may = 0, errors = 0;
  for (int v = 0; v < K.height; ++v)
    for (int u = 0; u < K.width; ++u) {
      const Vec3d d = T_W_C.linear() * K.unproject(u, v);
      const bool inner = slab_hit(T_W_C.translation(), d, -kCoverageMargin_m);
      const bool outer = slab_hit(T_W_C.translation(), d, kCoverageMargin_m);
      const bool rendered = view.object_ids.at<int32_t>(v, u) == 5;
      must += inner;
      may += outer;
      covered += rendered;
      errors += (inner && !rendered) || (rendered && !outer);
    }
  std::printf("box coverage: %d pixels rendered, %d predicted (%d within the margin), %d errors\n",
              covered, must, may - must, errors);
  EXPECT_GT(must, 500);
  EXPECT_EQ(errors, 0);
}

TEST(Render, TexturesLandWhereExpectedUprightAndUnmirrored) {
  // A poster on the plane x = 2, facing the camera (-x): right = -y... seen from the camera at
  // the origin looking along +x, the image's right is world -y and its up is world +z.
  // Quadrants of 8 x 8 texels, so that bilinear sampling near their centres is uniform.
  cv::Mat tex(16, 16, CV_8UC3);
  tex(cv::Rect(0, 0, 8, 8)).setTo(cv::Scalar(0, 0, 255));    // top-left red
  tex(cv::Rect(8, 0, 8, 8)).setTo(cv::Scalar(0, 255, 0));    // top-right green
  tex(cv::Rect(0, 8, 8, 8)).setTo(cv::Scalar(255, 0, 0));    // bottom-left blue
  tex(cv::Rect(8, 8, 8, 8)).setTo(cv::Scalar(0, 255, 255));  // bottom-right yellow
  WorldMesh poster = quad_mesh(Vec3d(2, 0, 1), Vec3d(0, -0.5, 0), Vec3d(0, 0, 0.5), 1);
  poster.material.rgb = Vec3f::Ones();
  poster.material.texture = tex;
  const WorldScene scene({poster});
  RenderConfig flat;  // unshaded, so pixels show the albedo
  flat.ambient = 1.0f;
  flat.diffuse = 0.0f;
  const PinholeIntrinsics K = small_camera();
  const Pose T_W_C = looking_along_x(Vec3d(0, 0, 1));
  const RenderedView view = render_rgbd(scene, K, T_W_C, flat);
  // Quadrant centres at y = -+0.25, z = 1 +- 0.25 project to these pixels.
  auto pixel_of = [&](const Vec3d& p_W) {
    const Vec3d p = T_W_C.inverse() * p_W;
    return cv::Point(static_cast<int>(std::lround(K.fx * p.x() / p.z() + K.cx)),
                     static_cast<int>(std::lround(K.fy * p.y() / p.z() + K.cy)));
  };
  const std::array<std::pair<Vec3d, cv::Vec3b>, 4> expected = {{
      {Vec3d(2, 0.25, 1.25), {0, 0, 255}},    // left-top of the poster as seen: red
      {Vec3d(2, -0.25, 1.25), {0, 255, 0}},   // right-top: green
      {Vec3d(2, 0.25, 0.75), {255, 0, 0}},    // left-bottom: blue
      {Vec3d(2, -0.25, 0.75), {0, 255, 255}}  // right-bottom: yellow
  }};
  for (const auto& [p, bgr] : expected) {
    const cv::Point px = pixel_of(p);
    const cv::Vec3b got = view.bgr.at<cv::Vec3b>(px);
    EXPECT_EQ(got, bgr) << "at pixel " << px << " for world point " << p.transpose();
  }
  // The left-top quadrant is to the left of and above the image centre.
  EXPECT_LT(pixel_of(expected[0].first).x, K.cx);
  EXPECT_LT(pixel_of(expected[0].first).y, K.cy);
}

TEST(Render, AWallHidesWhatIsBehindIt) {
  // Camera at x = 0 facing +x; a wall at x = 2; a box at x = 4 that the wall hides fully.
  const WorldScene scene(
      {box_mesh({2, -20, -20}, {2.1, 20, 20}, 1), box_mesh({4, -0.5, 0.5}, {4.5, 0.5, 1.5}, 2)});
  const PinholeIntrinsics K = small_camera();
  const Pose T_W_C = looking_along_x(Vec3d(0, 0, 1));
  const RenderedView view = render_rgbd(scene, K, T_W_C, RenderConfig{}, 0, true);
  EXPECT_EQ(cv::countNonZero(view.object_ids == 2), 0);
  EXPECT_EQ(cv::countNonZero(view.object_ids == 1), K.width * K.height);
  EXPECT_NEAR(view.depth_m.at<float>(K.height / 2, K.width / 2), 2.0, kDepthTolerance_m);
  EXPECT_FALSE(scene.visible(T_W_C.translation(), Vec3d(4, 0, 1)));
}

TEST(Render, SurfacesBeyondTheCamerasRangeHaveNoDepthButStillColour) {
  const WorldScene scene({box_mesh({25, -50, -50}, {25.5, 50, 50}, 0)});
  RenderConfig config;  // max_depth_m = 20
  const PinholeIntrinsics K = small_camera();
  RenderedView view = render_rgbd(scene, K, looking_along_x(Vec3d::Zero()), config, 0, true);
  EXPECT_EQ(cv::countNonZero(view.depth_m), 0);
  EXPECT_EQ(cv::countNonZero(view.object_ids == 0), K.width * K.height);
  EXPECT_GT(cv::norm(view.bgr, cv::NORM_L1), 0.0);
  config.max_depth_m = 30.0;
  view = render_rgbd(scene, K, looking_along_x(Vec3d::Zero()), config);
  EXPECT_EQ(cv::countNonZero(view.depth_m), K.width * K.height);
}

TEST(Render, DepthNoiseHasTheConfiguredSpreadAndDropoutRate) {
  const WorldScene scene({box_mesh({4, -50, -50}, {4.5, 50, 50}, 0)});
  RenderConfig config;
  config.noise.sigma_0_m = 0.01;
  config.noise.sigma_per_m2 = 0.002;
  config.noise.dropout_probability = 0.05;
  config.noise.seed = 9;
  const PinholeIntrinsics K = small_camera();
  const Pose T_W_C = looking_along_x(Vec3d::Zero());
  const RenderedView view = render_rgbd(scene, K, T_W_C, config, 3);
  const Vec3d n_C = T_W_C.linear().transpose() * Vec3d::UnitX();
  double sum = 0, sum2 = 0;
  int n = 0, dropped = 0;
  for (int v = 0; v < K.height; ++v)
    for (int u = 0; u < K.width; ++u) {
      const float z = view.depth_m.at<float>(v, u);
      if (z == 0.0f) {
        ++dropped;
        continue;
      }
      const double z_true = 4.0 / n_C.dot(K.unproject(u, v));
      const double sigma = 0.01 + 0.002 * z_true * z_true;
      const double e = (z - z_true) / sigma;  // standardised error
      sum += e;
      sum2 += e * e;
      ++n;
    }
  const double mean = sum / n, sd = std::sqrt(sum2 / n - mean * mean);
  const double drop_rate = static_cast<double>(dropped) / (K.width * K.height);
  std::printf(
      "noise: standardised error mean %.4f sd %.4f over %d pixels, dropout %.4f (want 0, 1, "
      "0.05)\n",
      mean, sd, n, drop_rate);
  const double N = K.width * K.height;
  EXPECT_LT(std::abs(mean), kStandardErrors / std::sqrt(n));  // 4 standard errors
  EXPECT_LT(std::abs(sd - 1.0), kStandardErrors / std::sqrt(2.0 * n));
  EXPECT_LT(std::abs(drop_rate - 0.05), kStandardErrors * std::sqrt(0.05 * 0.95 / N));
  // Another frame (noise stream) gives different noise, the same one the same noise.
  EXPECT_GT(cv::norm(render_rgbd(scene, K, T_W_C, config, 4).depth_m, view.depth_m, cv::NORM_INF),
            0.0);
  EXPECT_EQ(cv::norm(render_rgbd(scene, K, T_W_C, config, 3).depth_m, view.depth_m, cv::NORM_INF),
            0.0);
}

TEST(Render, OutputIsBitIdenticalForOneAndTwoThreads) {
  std::vector<WorldMesh> meshes;
  for (int i = 0; i < 20; ++i)
    meshes.push_back(box_mesh(Vec3d(2 + 0.3 * i, -2 + 0.2 * i, 0.1 * i),
                              Vec3d(2.2 + 0.3 * i, -1.7 + 0.2 * i, 0.5 + 0.1 * i),
                              static_cast<uint32_t>(i)));
  RenderConfig config;
  config.noise = sim::stereo_noise(1);
  const PinholeIntrinsics K = table_one_intrinsics().scaled(0.5);
  const Pose T_W_C = looking_along_x(Vec3d(0, 0, 1), 0.2, 0.3);
  RenderedView views[2];
  for (int threads : {1, 2}) {
    tbb::task_arena arena(threads);
    arena.execute([&] {
      const WorldScene scene(meshes);  // the BVH is built inside the arena too
      views[threads - 1] = render_rgbd(scene, K, T_W_C, config, 7, true);
    });
  }
  EXPECT_EQ(cv::norm(views[0].bgr, views[1].bgr, cv::NORM_INF), 0.0);
  EXPECT_EQ(std::memcmp(views[0].depth_m.data, views[1].depth_m.data,
                        views[0].depth_m.total() * sizeof(float)),
            0);
  EXPECT_EQ(cv::norm(views[0].object_ids, views[1].object_ids, cv::NORM_INF), 0.0);
}

TEST(RenderConfig, ValidationNamesTheField) {
  RenderConfig c;
  c.max_depth_m = -1.0;
  try {
    c.validate();
    FAIL();
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("RenderConfig.max_depth_m"), std::string::npos)
        << e.what();
  }
  c = RenderConfig{};
  c.noise.dropout_probability = 1.5;
  EXPECT_THROW(c.validate(), std::invalid_argument);
  c = RenderConfig{};
  c.light_dir_W = Vec3f(0, 0, 2);
  EXPECT_THROW(c.validate(), std::invalid_argument);
}

}  // namespace
}  // namespace vsep
