// Motion model, robot body and camera mount, and the simulated robot's frame schedule.

#include <gtest/gtest.h>

#include <chrono>
#include <numbers>
#include <opencv2/core.hpp>
#include <stdexcept>
#include <vector>

#include "vsep/engine/motion.hpp"
#include "vsep/sim/robot.hpp"

namespace vsep {
namespace {

constexpr double kPi = std::numbers::pi;
constexpr double kDeg = kPi / 180.0;
constexpr double kTimeTolerance_s = 1e-12;
// 170 -> -170 degrees goes through the yaw wrap and two degree-to-radian conversions.
constexpr double kWrappedTimeTolerance_s = 1e-9;
// Relative slack on the speed / yaw-rate limits: finite differences over 1000 steps round.
constexpr double kLimitRelativeSlack = 1e-9;
// The sampled yaw rate reaches the limit up to the finite-difference error of the 1000 steps.
constexpr double kRateAtLimitTolerance_rad_s = 1e-6;
// The camera axes and the determinant of a product of two rotations: double rounding.
constexpr double kRotationTolerance = 1e-12;
// Field of view from the Table 1 intrinsics, checked to 0.1 deg against the quoted values.
constexpr double kFovTolerance_deg = 0.1;
// Scaling the intrinsics by 1/4 is exact up to double rounding.
constexpr double kIntrinsicsTolerance = 1e-12;
// Interpolated camera pose (position, and the relative precision of isApprox): double rounding.
constexpr double kPoseTolerance_m = 1e-12;

State4 state(double x, double y, double z, double yaw_deg) {
  return {Vec3d(x, y, z), yaw_deg * kDeg};
}

TEST(Motion, TravelTimeIsTheSlowerOfTranslationAndTurning) {
  const MotionLimits L;  // 0.125 m/s, 15 deg/s
  EXPECT_NEAR(travel_time_s(state(0, 0, 1, 0), state(1, 0, 1, 0), L), 8.0, kTimeTolerance_s);
  EXPECT_NEAR(travel_time_s(state(0, 0, 1, 0), state(0, 0, 1, 90), L), 6.0, kTimeTolerance_s);
  EXPECT_NEAR(travel_time_s(state(0, 0, 1, 0), state(0.5, 0, 1, 90), L), 6.0,
              kTimeTolerance_s);  // 4 s vs 6 s
  EXPECT_NEAR(travel_time_s(state(0, 0, 1, 0), state(3, 4, 1, 10), L), 40.0, kTimeTolerance_s);
  // The yaw difference is wrapped: 170 -> -170 degrees is a 20 degree turn.
  EXPECT_NEAR(travel_time_s(state(0, 0, 1, 170), state(0, 0, 1, -170), L), 20.0 / 15.0,
              kWrappedTimeTolerance_s);
  EXPECT_EQ(travel_time_s(state(1, 2, 3, 4), state(1, 2, 3, 4), L), 0.0);
}

TEST(Motion, InterpolationNeverExceedsTheSpeedOrTheYawRate) {
  const MotionLimits L;
  const State4 a = state(0, 0, 1, 160),
               b = state(0.3, -0.2, 1.1, -150);  // turns +50 deg through 180
  const double T = travel_time_s(a, b, L);
  constexpr int kSteps = 1000;
  State4 prev = a;
  double max_speed = 0, max_rate = 0;
  for (int i = 1; i <= kSteps; ++i) {
    const State4 s = state_at(a, b, L, T * i / kSteps);
    max_speed = std::max(max_speed, (s.position - prev.position).norm() / (T / kSteps));
    max_rate = std::max(max_rate, std::abs(wrap_angle(s.yaw_rad - prev.yaw_rad)) / (T / kSteps));
    EXPECT_GT(s.yaw_rad, -kPi);
    EXPECT_LE(s.yaw_rad, kPi);
    prev = s;
  }
  std::printf(
      "segment of %.3f s: max speed %.6f m/s (v_t %.3f), max yaw rate %.6f rad/s (limit %.6f)\n", T,
      max_speed, L.v_t_m_s, max_rate, L.yaw_rate_max_rad_s);
  EXPECT_LE(max_speed, L.v_t_m_s * (1 + kLimitRelativeSlack));
  EXPECT_LE(max_rate, L.yaw_rate_max_rad_s * (1 + kLimitRelativeSlack));
  EXPECT_NEAR(max_rate, L.yaw_rate_max_rad_s,
              kRateAtLimitTolerance_rad_s);  // the turn is the slower part here
  const State4 end = state_at(a, b, L, T + 1.0);
  EXPECT_EQ(end.position, b.position);
  EXPECT_DOUBLE_EQ(end.yaw_rad, wrap_angle(b.yaw_rad));
}

TEST(Motion, LimitsAreValidated) {
  MotionLimits L;
  L.v_t_m_s = 0.0;
  EXPECT_THROW(L.validate(), std::invalid_argument);
  L = MotionLimits{};
  L.yaw_rate_max_rad_s = NAN;
  try {
    L.validate();
    FAIL();
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("yaw_rate_max_rad_s"), std::string::npos);
  }
}

TEST(CameraMount, OpticalAxisFollowsYawAndPitchesDown) {
  for (const double yaw : {0.0, 30.0, -120.0, 180.0}) {
    const double eta = 17.5 * kDeg, psi = yaw * kDeg;
    const Pose T_W_C = body_pose(state(1, 2, 3, yaw)) * camera_mount(eta);
    const Eigen::Matrix3d R = T_W_C.linear();
    const Vec3d z_expected(std::cos(psi) * std::cos(eta), std::sin(psi) * std::cos(eta),
                           -std::sin(eta));
    const Vec3d x_expected(std::sin(psi), -std::cos(psi), 0.0);  // image right = robot's right
    EXPECT_TRUE(R.col(2).isApprox(z_expected, kRotationTolerance)) << R.col(2).transpose();
    EXPECT_TRUE(R.col(0).isApprox(x_expected, kRotationTolerance)) << R.col(0).transpose();
    EXPECT_LT(R.col(1).z(), 0.0);  // image down points (mostly) down in the world
    EXPECT_NEAR(R.determinant(), 1.0, kRotationTolerance);
    EXPECT_TRUE(T_W_C.translation().isApprox(Vec3d(1, 2, 3)));
  }
}

TEST(CameraMount, QuaternionFormIsTheRotationMatricesItReplaced) {
  // body_pose and camera_mount are built from quaternions (pose_from, so that a pose sent
  // through TF comes back bit for bit; issue 23). Against the rotation matrices they replaced:
  // equal to rounding, so the geometry is the same.
  for (double yaw = -3.2; yaw < 3.2; yaw += 0.01) {
    const Eigen::Matrix3d R = Eigen::AngleAxisd(yaw, Vec3d::UnitZ()).toRotationMatrix();
    EXPECT_LT((body_pose({Vec3d::Zero(), yaw}).linear() - R).cwiseAbs().maxCoeff(), 1e-15);
  }
  for (double eta = -1.2; eta < 1.2; eta += 0.01) {
    Eigen::Matrix3d level;
    level.col(0) = -Vec3d::UnitY();
    level.col(1) = -Vec3d::UnitZ();
    level.col(2) = Vec3d::UnitX();
    const Eigen::Matrix3d R = Eigen::AngleAxisd(eta, Vec3d::UnitY()).toRotationMatrix() * level;
    EXPECT_LT((camera_mount(eta).linear() - R).cwiseAbs().maxCoeff(), 1e-15);
    EXPECT_EQ(camera_mount(eta).translation(), Vec3d::Zero());
  }
}

TEST(CameraIntrinsics, TableOneFieldOfViewSurvivesTheRenderScale) {
  const PinholeIntrinsics full = table_one_intrinsics();
  EXPECT_NEAR(full.fov_h_rad() / kDeg, 84.5, kFovTolerance_deg);  // "FoV about 85 x 55 degrees"
  EXPECT_NEAR(full.fov_v_rad() / kDeg, 54.0, kFovTolerance_deg);
  const PinholeIntrinsics quarter = full.scaled(0.25);
  EXPECT_EQ(quarter.width, 320);
  EXPECT_EQ(quarter.height, 180);
  EXPECT_NEAR(quarter.fx, 704.58 / 4, kIntrinsicsTolerance);
  EXPECT_NEAR(quarter.cx, 159.5,
              kIntrinsicsTolerance);  // still the image centre (pixel centres at integers)
  EXPECT_NEAR(quarter.fov_h_rad(), full.fov_h_rad(), kIntrinsicsTolerance);
  EXPECT_NEAR(quarter.fov_v_rad(), full.fov_v_rad(), kIntrinsicsTolerance);
  sim::CameraConfig bad;
  bad.render_scale = 0.0;
  EXPECT_THROW(bad.validate(), std::invalid_argument);
}

sim::SceneSpec empty_room() {
  sim::SceneSpec s;
  s.name = "room";
  s.bounds = {Vec3d(0, 0, 0), Vec3d(6, 6, 3)};
  s.start = state(1, 1, 1, 0);
  sim::ObjectSpec floor;
  floor.name = "floor";
  sim::PartSpec p;
  p.kind = sim::ShapeKind::kBox;
  p.size = Vec3d(6, 6, 0.1);
  p.T_W_P.translation() = Vec3d(3, 3, -0.05);
  floor.parts.push_back(p);
  s.objects.push_back(floor);
  return s;
}

TEST(SimRobot, TakesFramesAtTheRateWithExactStampsAndPoses) {
  const sim::World world(empty_room());
  sim::CameraConfig cc;
  cc.render_scale = 0.0625;  // 80 x 45: the poses are under test, not the pixels
  const sim::SimCamera camera(world, cc);
  sim::RobotConfig rc;  // 4 Hz
  sim::SimRobot robot(camera, world.start(), rc, /*start_time_s=*/10.0);

  const std::vector<State4> path = {state(2, 1, 1, 0), state(2, 1, 1, 90)};  // 8 s, then 6 s
  std::vector<CameraFrame> frames;
  std::vector<State4> states;  // the StateFrameSink's: the state each frame was taken from
  const auto result =
      robot.follow(path, sim::SimRobot::StateFrameSink{[&](const CameraFrame& f, const State4& xi) {
                     frames.push_back(f);
                     states.push_back(xi);
                   }});
  ASSERT_TRUE(result.ok());
  EXPECT_NEAR(result.duration_s, 14.0, kTimeTolerance_s);
  ASSERT_EQ(frames.size(), 57u);  // t = 10.00, 10.25, ..., 24.00
  EXPECT_EQ(result.frames, 57u);
  for (std::size_t k = 0; k < frames.size(); ++k) {
    const double t = 10.0 + static_cast<double>(k) / 4.0;
    EXPECT_EQ(frames[k].stamp_s, t);
    // The exact state at t: on the first segment until 18 s, then turning.
    const State4 xi = t <= 18.0 ? state_at(world.start(), path[0], rc.limits, t - 10.0)
                                : state_at(path[0], path[1], rc.limits, t - 18.0);
    EXPECT_TRUE(frames[k].T_W_C.isApprox(camera.T_W_C(xi), kPoseTolerance_m)) << "frame " << k;
    EXPECT_EQ(frames[k].T_W_C.matrix(), camera.T_W_C(states[k]).matrix()) << "frame " << k;
    EXPECT_EQ(frames[k].bgr.type(), CV_8UC3);
    EXPECT_EQ(frames[k].depth_m.type(), CV_32FC1);
    EXPECT_EQ(frames[k].bgr.cols, camera.intrinsics().width);
  }
  EXPECT_NEAR(frames[16].T_W_C.translation().x(), 1.5, kPoseTolerance_m);  // t = 14 s: half way
  EXPECT_NEAR(robot.time_s(), 24.0, kTimeTolerance_s);
  EXPECT_EQ(robot.state().position, path[1].position);

  // The next call neither repeats nor skips: its first frame is at 24.25 s.
  frames.clear();
  const auto hover = robot.hover(1.0, [&](const CameraFrame& f) { frames.push_back(f); });
  ASSERT_TRUE(hover.ok());
  ASSERT_EQ(frames.size(), 4u);
  EXPECT_EQ(frames.front().stamp_s, 24.25);
  EXPECT_EQ(frames.back().stamp_s, 25.0);
  EXPECT_EQ(robot.frames_taken(), 61u);
}

/// Keeps the calling thread busy for `ms` (wall time), so that a frame rendered ahead on a
/// TBB task really runs while the sink does.
void busy_for(double ms) {
  const auto until =
      std::chrono::steady_clock::now() + std::chrono::duration<double, std::milli>(ms);
  while (std::chrono::steady_clock::now() < until) {
  }
}

// follow() renders frame k + 1 on a TBB task while the sink handles frame k (the sink is
// busy for 3 ms per frame, so the two overlap): the frames must be those rendered one by one,
// pixels and depth bit for bit, the noise stream included.
TEST(SimRobot, FramesRenderedAheadEqualFramesRenderedOneByOne) {
  const sim::World world(empty_room());
  sim::CameraConfig cc;
  cc.render_scale = 0.125;  // 160 x 90
  cc.render.noise = sim::stereo_noise(7);
  const sim::SimCamera camera(world, cc);
  sim::RobotConfig rc;
  sim::SimRobot robot(camera, world.start(), rc);
  const std::vector<State4> path = {state(2, 1, 1, 0), state(2, 2, 1.2, 120)};
  std::vector<CameraFrame> frames;
  ASSERT_TRUE(robot
                  .follow(path,
                          [&](const CameraFrame& f) {
                            busy_for(3.0);
                            frames.push_back(f);
                          })
                  .ok());
  ASSERT_EQ(frames.size(), robot.frames_taken());
  ASSERT_GT(frames.size(), 20u);
  const double t1 = travel_time_s(world.start(), path[0], rc.limits);
  for (std::size_t k = 0; k < frames.size(); ++k) {
    const double t = static_cast<double>(k) / rc.frame_rate_hz;
    EXPECT_EQ(frames[k].stamp_s, t);
    const State4 xi = t <= t1 ? state_at(world.start(), path[0], rc.limits, t)
                              : state_at(path[0], path[1], rc.limits, t - t1);
    const CameraFrame one = camera.capture(xi, t, k);
    EXPECT_EQ(frames[k].T_W_C.matrix(), one.T_W_C.matrix()) << "frame " << k;
    EXPECT_EQ(cv::norm(frames[k].bgr, one.bgr, cv::NORM_INF), 0.0) << "frame " << k;
    EXPECT_EQ(cv::norm(frames[k].depth_m, one.depth_m, cv::NORM_INF), 0.0) << "frame " << k;
    EXPECT_GT(cv::countNonZero(frames[k].depth_m), 0) << "frame " << k;  // the room is in view
  }
}

// A sink that throws (while the next frame is being rendered) ends the call with its
// exception after the frames before it, in order; the robot is at the path's end, as the
// header says, and the next call goes on from there.
TEST(SimRobot, AnExceptionFromTheSinkPropagatesAfterTheFramesBeforeIt) {
  const sim::World world(empty_room());
  sim::CameraConfig cc;
  cc.render_scale = 0.0625;
  const sim::SimCamera camera(world, cc);
  sim::SimRobot robot(camera, world.start(), sim::RobotConfig{});
  std::vector<double> stamps;
  const std::vector<State4> path = {state(2, 1, 1, 0)};  // 8 s from the start
  EXPECT_THROW((void)robot.follow(path,
                                  [&](const CameraFrame& f) {
                                    stamps.push_back(f.stamp_s);
                                    busy_for(2.0);
                                    if (stamps.size() == 4) throw std::runtime_error("sink");
                                  }),
               std::runtime_error);
  EXPECT_EQ(stamps, (std::vector<double>{0.0, 0.25, 0.5, 0.75}));
  EXPECT_EQ(robot.state().position, path[0].position);
  EXPECT_NEAR(robot.time_s(), 8.0, kTimeTolerance_s);
  EXPECT_EQ(robot.frames_taken(), 33u);  // t = 0 .. 8 s
  stamps.clear();
  ASSERT_TRUE(robot.hover(0.5, [&](const CameraFrame& f) { stamps.push_back(f.stamp_s); }).ok());
  EXPECT_EQ(stamps, (std::vector<double>{8.25, 8.5}));
}

TEST(SimRobot, RejectsInvalidWaypointsWithoutMoving) {
  const sim::World world(empty_room());
  sim::CameraConfig cc;
  cc.render_scale = 0.0625;
  const sim::SimCamera camera(world, cc);
  sim::SimRobot robot(camera, world.start(), sim::RobotConfig{});
  const std::vector<State4> bad = {state(2, 1, 1, 0), state(NAN, 1, 1, 0)};
  int n = 0;
  const auto r = robot.follow(bad, [&](const CameraFrame&) { ++n; });
  EXPECT_EQ(r.status, sim::FollowStatus::kInvalidWaypoint);
  EXPECT_EQ(n, 0);
  EXPECT_EQ(robot.time_s(), 0.0);
  EXPECT_EQ(robot.hover(-1.0, sim::SimRobot::FrameSink{}).status,
            sim::FollowStatus::kInvalidDuration);
  sim::RobotConfig rc;
  rc.frame_rate_hz = 0.0;
  EXPECT_THROW(sim::SimRobot(camera, world.start(), rc), std::invalid_argument);
}

}  // namespace
}  // namespace vsep
