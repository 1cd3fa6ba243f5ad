#pragma once
// Basic geometric types shared by every layer.
//
// Frames: world W is z-up. Camera frames are optical frames (x right, y down, z forward),
// the OpenCV/ROS convention; a pose T_W_C maps camera coordinates to world coordinates.

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <cmath>

namespace vsep {

using Vec3d = Eigen::Vector3d;
using Vec3f = Eigen::Vector3f;
using Pose = Eigen::Isometry3d;  // rigid transform, e.g. T_W_C (camera -> world)

/// Axis-aligned box [min, max]; used for the exploration bounds V^E.
struct Aabb {
  Vec3d min = Vec3d::Zero();
  Vec3d max = Vec3d::Zero();

  [[nodiscard]] Vec3d size() const { return max - min; }
  [[nodiscard]] Vec3d center() const { return 0.5 * (min + max); }
  [[nodiscard]] double volume() const {
    const Vec3d s = size();
    return s.x() * s.y() * s.z();
  }
  [[nodiscard]] bool valid() const {
    return min.allFinite() && max.allFinite() && (max.array() > min.array()).all();
  }
  [[nodiscard]] bool contains(const Vec3d& p) const {
    return (p.array() >= min.array()).all() && (p.array() <= max.array()).all();
  }
  [[nodiscard]] Aabb expanded(double margin) const {
    return {min - Vec3d::Constant(margin), max + Vec3d::Constant(margin)};
  }
};

/// Pinhole intrinsics. Pixel (u, v) has its centre at integer coordinates (OpenCV
/// convention): a camera point (x, y, z) projects to u = fx x/z + cx, v = fy y/z + cy.
struct PinholeIntrinsics {
  double fx = 0.0;
  double fy = 0.0;
  double cx = 0.0;
  double cy = 0.0;
  int width = 0;
  int height = 0;

  [[nodiscard]] bool valid() const {
    return std::isfinite(fx) && std::isfinite(fy) && std::isfinite(cx) && std::isfinite(cy) &&
           fx > 0.0 && fy > 0.0 && width > 0 && height > 0;
  }
  /// Intrinsics of the same camera rendered at `scale` times the resolution.
  [[nodiscard]] PinholeIntrinsics scaled(double scale) const;
  /// Horizontal and vertical field of view in radians.
  [[nodiscard]] double fov_h_rad() const;
  [[nodiscard]] double fov_v_rad() const;
  /// Unit-depth ray (x/z, y/z, 1) through pixel (u, v).
  [[nodiscard]] Vec3d unproject(double u, double v) const {
    return {(u - cx) / fx, (v - cy) / fy, 1.0};
  }
};

/// Robot configuration xi = [x, y, z, psi] (paper §IV); roll and pitch are near zero.
struct State4 {
  Vec3d position = Vec3d::Zero();
  double yaw_rad = 0.0;
};

/// Body pose of a yaw-only robot: x forward, y left, z up. Equal, bit for bit, to
/// pose_from(s.position, yaw_rotation(s.yaw_rad)): a transform that went through a ROS
/// message (translation and quaternion in doubles) composes to the same pose.
[[nodiscard]] Pose body_pose(const State4& s);

/// Optical camera frame of a camera on the body pitched down by `pitch_down_rad`
/// (η^m), looking along the body x axis: T_B_C = pose_from(0, camera_mount_rotation(η^m)).
[[nodiscard]] Pose camera_mount(double pitch_down_rad);

/// The rotations of body_pose and camera_mount as unit quaternions, as TF messages carry them.
[[nodiscard]] Eigen::Quaterniond yaw_rotation(double yaw_rad);
[[nodiscard]] Eigen::Quaterniond camera_mount_rotation(double pitch_down_rad);

/// The pose with this translation and the rotation of `rotation` normalised (a quaternion
/// read from a message need not be exactly unit). Every pose vsep builds from a quaternion,
/// in the simulator and from TF, goes through this one function, so the same doubles give the
/// same pose.
[[nodiscard]] Pose pose_from(const Vec3d& translation, const Eigen::Quaterniond& rotation);

[[nodiscard]] inline bool is_finite(const Pose& T) {
  return T.matrix().allFinite();
}

/// Wraps an angle to (-pi, pi].
[[nodiscard]] double wrap_angle(double a);

}  // namespace vsep
