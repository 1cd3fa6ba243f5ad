#include "vsep/kernels/geometry.hpp"

#include <numbers>

namespace vsep {

PinholeIntrinsics PinholeIntrinsics::scaled(double scale) const {
  PinholeIntrinsics k = *this;
  k.width = static_cast<int>(std::lround(width * scale));
  k.height = static_cast<int>(std::lround(height * scale));
  // Pixel centres at integer coordinates: the continuous image edge -0.5 maps to -0.5.
  k.fx = fx * scale;
  k.fy = fy * scale;
  k.cx = (cx + 0.5) * scale - 0.5;
  k.cy = (cy + 0.5) * scale - 0.5;
  return k;
}

double PinholeIntrinsics::fov_h_rad() const {
  return std::atan((cx + 0.5) / fx) + std::atan((width - 0.5 - cx) / fx);
}

double PinholeIntrinsics::fov_v_rad() const {
  return std::atan((cy + 0.5) / fy) + std::atan((height - 0.5 - cy) / fy);
}

Pose body_pose(const State4& s) {
  Pose T = Pose::Identity();
  T.linear() = Eigen::AngleAxisd(s.yaw_rad, Vec3d::UnitZ()).toRotationMatrix();
  T.translation() = s.position;
  return T;
}

Pose camera_mount(double pitch_down_rad) {
  // Optical axes expressed in the body frame for a level camera looking along +x:
  // optical z = body x, optical x = -body y, optical y = -body z.
  Eigen::Matrix3d R_B_level;
  R_B_level.col(0) = -Vec3d::UnitY();
  R_B_level.col(1) = -Vec3d::UnitZ();
  R_B_level.col(2) = Vec3d::UnitX();
  // Pitch down is a positive rotation about the body y axis (nose down).
  const Eigen::Matrix3d R_pitch = Eigen::AngleAxisd(pitch_down_rad, Vec3d::UnitY()).toRotationMatrix();
  Pose T = Pose::Identity();
  T.linear() = R_pitch * R_B_level;
  return T;
}

double wrap_angle(double a) {
  constexpr double kTwoPi = 2.0 * std::numbers::pi;
  a = std::fmod(a + std::numbers::pi, kTwoPi);
  if (a <= 0.0) a += kTwoPi;
  return a - std::numbers::pi;
}

}  // namespace vsep
