// The scenes in data/scenes: each loads, renders from its start state, and has every salient
// object visible from somewhere in free space within the sensor range; in the arena a pose
// behind a wall sees the wall and not the painting on its other side.

#include <gtest/gtest.h>

#include <algorithm>
#include <numbers>
#include <opencv2/core.hpp>

#include "support/sim_frames.hpp"
#include "support/test_paths.hpp"
#include "vsep/io/scene_file.hpp"
#include "vsep/sim/camera.hpp"

namespace vsep {
namespace {

constexpr double kSensorRange_m = 5.0;  // d_max^sensor, Table I
constexpr int kMinPixels = 20;          // "visible": at least this many pixels at 160 x 90
constexpr int kMaxCandidates = 60;      // free poses tried per object, nearest first
// Summed per-channel colour standard deviation (grey levels) above which an image is not blank.
constexpr double kMinImageSd = 10.0;
// Rendered (float) centre depth vs the wall face at x = 3.54 m, given to the centimetre.
constexpr double kWallDepthTolerance_m = 0.01;

sim::World load(const std::string& name) {
  return sim::World(io::load_scene(test::data_path("scenes/" + name + ".yaml")));
}

class Preset : public ::testing::TestWithParam<std::string> {};

TEST_P(Preset, LoadsAndRendersFromItsStartState) {
  const sim::World world = load(GetParam());
  EXPECT_EQ(world.spec().name, GetParam());
  EXPECT_TRUE(world.is_free(world.start().position));
  EXPECT_FALSE(world.salient_objects().empty());
  const sim::SimCamera camera(world, sim::CameraConfig{});
  const CameraFrame f = camera.capture(world.start(), 0.0);
  ASSERT_EQ(f.bgr.cols, 320);
  ASSERT_EQ(f.bgr.rows, 180);
  // The rooms are closed: every pixel sees a surface, no further than the room's diagonal.
  const double diagonal = world.bounds().size().norm() + 1.0;
  double lo = 0, hi = 0;
  cv::minMaxLoc(f.depth_m, &lo, &hi);
  EXPECT_GT(lo, 0.0);
  EXPECT_LT(hi, diagonal);
  cv::Scalar mean, sd;
  cv::meanStdDev(f.bgr, mean, sd);
  std::printf("%s: start view depth %.2f to %.2f m, colour mean %.0f sd %.0f\n", GetParam().c_str(),
              lo, hi, (mean[0] + mean[1] + mean[2]) / 3, (sd[0] + sd[1] + sd[2]) / 3);
  EXPECT_GT(sd[0] + sd[1] + sd[2], kMinImageSd);  // not a blank image
}

TEST_P(Preset, EverySalientObjectIsVisibleFromFreeSpace) {
  const sim::World world = load(GetParam());
  sim::CameraConfig cc;
  cc.render_scale = 0.125;  // 160 x 90
  const sim::SimCamera camera(world, cc);

  // Free positions on a 0.5 m grid at three heights.
  const Aabb& b = world.bounds();
  std::vector<Vec3d> free;
  for (const double fz : {0.3, 0.5, 0.75})
    for (double x = b.min.x() + 0.5; x < b.max.x(); x += 0.5)
      for (double y = b.min.y() + 0.5; y < b.max.y(); y += 0.5) {
        const Vec3d p(x, y, b.min.z() + fz * b.size().z());
        if (world.is_free(p)) free.push_back(p);
      }
  ASSERT_GT(free.size(), 20u);

  for (const uint32_t id : world.salient_objects()) {
    const Vec3d c = world.object_bounds(id).center();
    std::vector<Vec3d> candidates = free;
    std::sort(candidates.begin(), candidates.end(),
              [&](const Vec3d& p, const Vec3d& q) { return (p - c).norm() < (q - c).norm(); });
    int best = 0, tried = 0;
    Vec3d where = Vec3d::Zero();
    for (const Vec3d& p : candidates) {
      if ((p - c).head<2>().norm() < 0.8) continue;  // too close to look at it
      if (++tried > kMaxCandidates) break;
      // Occlusion query first: skip poses with no line of sight to the point of the object's
      // bounding box nearest to them.
      const Aabb& ob = world.object_bounds(id);
      if (!world.scene().visible(p, p.cwiseMax(ob.min).cwiseMin(ob.max), 0.05)) continue;
      const State4 xi{p, std::atan2(c.y() - p.y(), c.x() - p.x())};
      const RenderedView view = camera.render(camera.T_W_C(xi), true);
      const int pixels = test::object_pixels(view, id, kSensorRange_m);
      if (pixels > best) {
        best = pixels;
        where = p;
      }
      if (best >= kMinPixels) break;
    }
    std::printf("%s: %-24s %4d pixels from free pose [%.1f, %.1f, %.2f]\n", GetParam().c_str(),
                world.object(id).name.c_str(), best, where.x(), where.y(), where.z());
    EXPECT_GE(best, kMinPixels) << world.object(id).name << " is not visible from free space";
  }
}

INSTANTIATE_TEST_SUITE_P(Scenes, Preset,
                         ::testing::Values("arena", "machine_shop", "e_low", "e_medium", "e_high",
                                           "e_x"),
                         [](const auto& param_info) { return param_info.param; });

TEST(Arena, APoseBehindAWallSeesTheWallNotThePaintingOnItsOtherSide) {
  const sim::World world = load("arena");
  const sim::SimCamera camera(world, sim::CameraConfig{});
  const State4 xi{Vec3d(2.6, 1.5, 1.1), 0.0};  // west of the vertical wall, facing it
  ASSERT_TRUE(world.is_free(xi.position));
  uint32_t wall = 0, portrait = 0;
  for (uint32_t i = 0; i < world.num_objects(); ++i) {
    if (world.object(i).name == "wall_vertical") wall = i;
    if (world.object(i).name == "portrait_partition") portrait = i;
  }
  const Pose T_W_C = camera.T_W_C(xi);
  const Vec3d portrait_C = T_W_C.inverse() * world.object_bounds(portrait).center();
  const PinholeIntrinsics& K = camera.intrinsics();
  // The portrait is inside the frustum, so only the wall can hide it.
  ASSERT_GT(portrait_C.z(), 0.0);
  EXPECT_NEAR(K.fx * portrait_C.x() / portrait_C.z() + K.cx, K.cx, K.width / 2.0);
  EXPECT_NEAR(K.fy * portrait_C.y() / portrait_C.z() + K.cy, K.cy, K.height / 2.0);
  const RenderedView view = camera.render(T_W_C, true);
  EXPECT_EQ(cv::countNonZero(view.object_ids == static_cast<int>(portrait)), 0);
  EXPECT_GT(cv::countNonZero(view.object_ids == static_cast<int>(wall)), K.width * K.height / 2);
  EXPECT_FALSE(world.scene().visible(T_W_C.translation(), world.object_bounds(portrait).center()));
  // The centre pixel's depth is the distance to the wall's face (x = 3.54) along the axis.
  const Vec3d axis = T_W_C.linear().col(2);
  EXPECT_NEAR(view.depth_m.at<float>(90, 160), (3.54 - 2.6) / axis.x(), kWallDepthTolerance_m);
}

}  // namespace
}  // namespace vsep
