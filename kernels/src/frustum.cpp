#include "vsep/kernels/frustum.hpp"

#include <cmath>
#include <stdexcept>

namespace vsep {
namespace {

constexpr double kMaxFovRad = deg_to_rad(170.0);  // the ray set grows without bound at 180°
constexpr double kMaxPitchRad = deg_to_rad(90.0);

[[noreturn]] void fail(const std::string& prefix, const std::string& what) {
  throw std::invalid_argument(prefix + "." + what);
}

}  // namespace

void validate(const CameraModel& c, const std::string& prefix) {
  auto fov_ok = [](double a) { return std::isfinite(a) && a > 0.0 && a <= kMaxFovRad; };
  if (!fov_ok(c.fov_vertical_rad))
    fail(prefix,
         "fov_vertical_rad must lie in (0, 170°], got " + std::to_string(c.fov_vertical_rad));
  if (!fov_ok(c.fov_horizontal_rad))
    fail(prefix,
         "fov_horizontal_rad must lie in (0, 170°], got " + std::to_string(c.fov_horizontal_rad));
  if (!std::isfinite(c.pitch_down_rad) || std::abs(c.pitch_down_rad) > kMaxPitchRad)
    fail(prefix, "pitch_down_rad must lie in [-90°, 90°], got " + std::to_string(c.pitch_down_rad));
  if (!std::isfinite(c.max_range_m) || c.max_range_m <= 0.0)
    fail(prefix, "max_range_m must be finite and > 0, got " + std::to_string(c.max_range_m));
}

Eigen::Matrix3d camera_rotation(const CameraModel& camera, double yaw_rad) {
  return Eigen::AngleAxisd(yaw_rad, Vec3d::UnitZ()).toRotationMatrix() *
         camera_mount(camera.pitch_down_rad).linear();
}

Frustum::Frustum(const CameraModel& camera, const State4& state)
    : Frustum(camera, camera_mount(camera.pitch_down_rad).linear(), state) {}

Frustum::Frustum(const CameraModel& camera, const Eigen::Matrix3d& R_B_C, const State4& state)
    : origin_(state.position),
      R_W_C_(Eigen::AngleAxisd(state.yaw_rad, Vec3d::UnitZ()).toRotationMatrix() * R_B_C),
      tan_half_h_(std::tan(0.5 * camera.fov_horizontal_rad)),
      tan_half_v_(std::tan(0.5 * camera.fov_vertical_rad)),
      inv_norm_h_(1.0 / std::sqrt(1.0 + tan_half_h_ * tan_half_h_)),
      inv_norm_v_(1.0 / std::sqrt(1.0 + tan_half_v_ * tan_half_v_)),
      max_range_(camera.max_range_m),
      max_range_sq_(camera.max_range_m * camera.max_range_m) {}

Aabb Frustum::bounding_box() const {
  Aabb box{origin_, origin_};
  for (const double sx : {-1.0, 1.0}) {
    for (const double sy : {-1.0, 1.0}) {
      const Vec3d corner_C(sx * tan_half_h_ * max_range_, sy * tan_half_v_ * max_range_,
                           max_range_);
      const Vec3d corner_W = origin_ + R_W_C_ * corner_C;
      box.min = box.min.cwiseMin(corner_W);
      box.max = box.max.cwiseMax(corner_W);
    }
  }
  const Vec3d ball(max_range_, max_range_, max_range_);
  box.min = box.min.cwiseMax(origin_ - ball);
  box.max = box.max.cwiseMin(origin_ + ball);
  return box;
}

}  // namespace vsep
