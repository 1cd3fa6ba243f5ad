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

Eigen::Quaterniond yaw_rotation(double yaw_rad) {
  return {std::cos(0.5 * yaw_rad), 0.0, 0.0, std::sin(0.5 * yaw_rad)};
}

Eigen::Quaterniond camera_mount_rotation(double pitch_down_rad) {
  // Optical axes expressed in the body frame for a level camera looking along +x: optical
  // z = body x, optical x = -body y, optical y = -body z. That matrix's quaternion is exact
  // (w = x = -y = z = 0.5; Eigen's (w, x, y, z) below).
  const Eigen::Quaterniond level(0.5, -0.5, 0.5, -0.5);
  // Pitch down is a positive rotation about the body y axis (nose down).
  const Eigen::Quaterniond pitch(std::cos(0.5 * pitch_down_rad), 0.0,
                                 std::sin(0.5 * pitch_down_rad), 0.0);
  return pitch * level;
}

Pose pose_from(const Vec3d& translation, const Eigen::Quaterniond& rotation) {
  Pose T = Pose::Identity();
  T.linear() = rotation.normalized().toRotationMatrix();
  T.translation() = translation;
  return T;
}

Pose body_pose(const State4& s) {
  return pose_from(s.position, yaw_rotation(s.yaw_rad));
}

Pose camera_mount(double pitch_down_rad) {
  return pose_from(Vec3d::Zero(), camera_mount_rotation(pitch_down_rad));
}

double wrap_angle(double a) {
  constexpr double kTwoPi = 2.0 * std::numbers::pi;
  a = std::fmod(a + std::numbers::pi, kTwoPi);
  if (a <= 0.0) a += kTwoPi;
  return a - std::numbers::pi;
}

}  // namespace vsep
