#pragma once
// The planner's camera model and the camera frustum at a configuration ξ = [x, y, z, ψ]
// (paper §IV-B.1): a camera on the body, pitched down by η^m, with field of view
// [a_v, a_h] and a maximum effective distance d_max^planner.
//
// The frustum is the set of points q whose camera coordinates q_C = T_C_W q satisfy
//   z_C > 0,  |x_C| <= tan(a_h / 2) z_C,  |y_C| <= tan(a_v / 2) z_C,  |q - p| <= d_max,
// a rectangular pyramid cut by a sphere (NBVP's FoV planes plus its range test). The
// camera centre is the robot position p (no lever arm), as in NBVP and VSEP. Gains count a
// voxel when its centre lies in the frustum; every gain kernel, reference and baseline uses
// this same test so that they count the same set of voxels.
//
// Frustum is a small value type: cheap to build per viewpoint, immutable, thread-safe.

#include <cstddef>
#include <cstdint>
#include <string>

#include "vsep/kernels/geometry.hpp"

namespace vsep {

[[nodiscard]] constexpr double deg_to_rad(double deg) {
  return deg * 0.017453292519943295;
}

struct CameraModel {
  double fov_vertical_rad = deg_to_rad(55.0);    // a_v
  double fov_horizontal_rad = deg_to_rad(85.0);  // a_h
  double pitch_down_rad = deg_to_rad(17.5);      // η^m, positive looks down
  double max_range_m = 4.5;                      // d_max^planner (< d_max^sensor)

  /// Paper Table I: [55°, 85°], 17.5° down, 4.5 m.
  [[nodiscard]] static CameraModel table_i() { return {}; }
  /// The released simulation preset: [60°, 90°], 15° down. Its planner range is not given
  /// apart from the 6 m saliency-gain range, which is used here; override as needed.
  [[nodiscard]] static CameraModel sim_preset() {
    return {deg_to_rad(60.0), deg_to_rad(90.0), deg_to_rad(15.0), 6.0};
  }
};

/// Throws std::invalid_argument naming the field: FoV angles in (0°, 170°], pitch within
/// ±90°, range finite and > 0. `prefix` is prepended to the message (e.g. "GainConfig.camera").
void validate(const CameraModel& camera, const std::string& prefix = "CameraModel");

/// Camera orientation in the world for a yaw-only robot: R_W_C = R_z(ψ) R_B_C(η^m).
[[nodiscard]] Eigen::Matrix3d camera_rotation(const CameraModel& camera, double yaw_rad);

class Frustum {
 public:
  Frustum(const CameraModel& camera, const State4& state);
  /// Same, with the mount rotation R_B_C = camera_mount(camera.pitch_down_rad).linear()
  /// computed once by the caller (bit-identical result, one sincos fewer per viewpoint).
  Frustum(const CameraModel& camera, const Eigen::Matrix3d& R_B_C, const State4& state);

  [[nodiscard]] const Vec3d& origin() const { return origin_; }
  [[nodiscard]] const Eigen::Matrix3d& R_W_C() const { return R_W_C_; }
  [[nodiscard]] double max_range_m() const { return max_range_; }

  /// Point in the frustum (boundary included, the camera centre itself excluded).
  [[nodiscard, gnu::always_inline]] bool contains(const Vec3d& p_W) const {
    const Vec3d d = p_W - origin_;
    return contains_offset(d, d.squaredNorm());
  }
  /// The same for the point origin() + d, with d_sq = d.squaredNorm() computed by the caller.
  [[nodiscard, gnu::always_inline]] bool contains_offset(const Vec3d& d, double d_sq) const {
    if (d_sq > max_range_sq_) return false;
    const double z = R_W_C_.col(2).dot(d);
    if (!(z > 0.0)) return false;
    const double x = R_W_C_.col(0).dot(d);
    const double y = R_W_C_.col(1).dot(d);
    return std::abs(x) <= tan_half_h_ * z && std::abs(y) <= tan_half_v_ * z;
  }

  /// Conservative: false only when the ball (centre, radius) misses the frustum. (The sums
  /// are written out in the order may_intersect_balls evaluates them.)
  [[nodiscard]] bool may_intersect_ball(const Vec3d& centre, double radius) const {
    const double dx = centre.x() - origin_.x(), dy = centre.y() - origin_.y(),
                 dz = centre.z() - origin_.z();
    const double reach = max_range_ + radius;
    if (dx * dx + dy * dy + dz * dz > reach * reach) return false;
    const Eigen::Matrix3d& R = R_W_C_;  // camera coordinates: the columns' dot products
    const double x = R(0, 0) * dx + R(1, 0) * dy + R(2, 0) * dz;
    const double y = R(0, 1) * dx + R(1, 1) * dy + R(2, 1) * dz;
    const double z = R(0, 2) * dx + R(1, 2) * dy + R(2, 2) * dz;
    // Side planes through the camera centre, inward unit normals (∓1, 0, tan) / |.|.
    return (tan_half_h_ * z - x) * inv_norm_h_ >= -radius &&
           (tan_half_h_ * z + x) * inv_norm_h_ >= -radius &&
           (tan_half_v_ * z - y) * inv_norm_v_ >= -radius &&
           (tan_half_v_ * z + y) * inv_norm_v_ >= -radius;
  }

  /// may_intersect_ball for the n balls of centres (x[i], y[i], z[i]) and radii radius[i]:
  /// writes the indices of those it is true for to `out` (room for n), in increasing order,
  /// and returns their count. Four balls at a time with AVX2 where the CPU has it (chosen at
  /// run time), else two with SSE2 where the build has it: the gain kernels' culls of their
  /// bricks, without a call and a hard-to-predict branch per brick. The same arithmetic, so
  /// the same answers, with the project's -ffp-contract=off (an inline may_intersect_ball
  /// compiled by a caller that contracts into FMAs may round differently in the last bit).
  std::size_t may_intersect_balls(const double* x, const double* y, const double* z,
                                  const double* radius, std::size_t n, uint32_t* out) const;
  /// Test hook: may_intersect_balls takes four balls at a time with AVX2 when `on` and the CPU
  /// has it (the default), else two with SSE2. Returns the previous setting. Safe while culls
  /// run (an atomic flag; both paths give the same answers).
  static bool use_avx2(bool on);

  /// A box that contains the frustum: the hull of the camera centre and the pyramid's
  /// cross-section at depth d_max (the spherical cap lies inside that pyramid), clamped to
  /// the range ball.
  [[nodiscard]] Aabb bounding_box() const;

 private:
  Vec3d origin_;
  Eigen::Matrix3d R_W_C_;
  double tan_half_h_, tan_half_v_;
  double inv_norm_h_, inv_norm_v_;  // 1 / sqrt(1 + tan²)
  double max_range_, max_range_sq_;
};

}  // namespace vsep
