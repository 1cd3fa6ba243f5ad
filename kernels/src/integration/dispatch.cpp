// Depth integration's public calls (depth_integration.hpp): validation of the pose, intrinsics,
// image and config, and the choice of kernel: the dense scan (dense_scan.cpp) for depth images
// where it applies, else the per-ray slab walks (slab_walk.cpp).

#include <optional>
#include <span>
#include <string>
#include <utility>

#include "rays.hpp"

namespace vsep {
namespace {

using integration::RayContext;
using integration::reject;

/// Rotation orthonormal with det +1, last row (0 0 0 1): a scaled or sheared pose would
/// silently distort every ray.
bool is_rigid(const Pose& T) {
  constexpr double kTolerance = 1e-6;
  const Eigen::Matrix3d R = T.linear();
  return (R.transpose() * R - Eigen::Matrix3d::Identity()).cwiseAbs().maxCoeff() < kTolerance &&
         R.determinant() > 0.0 && T.matrix().row(3).isApprox(Eigen::RowVector4d(0, 0, 0, 1));
}

std::string check_config(const IntegrationConfig& c) {
  if (!std::isfinite(c.max_range_m) || c.max_range_m <= 0.0)
    return "max_range_m must be finite and > 0";
  if (!std::isfinite(c.min_range_m) || c.min_range_m < 0.0 || c.min_range_m >= c.max_range_m)
    return "min_range_m must be finite, >= 0 and < max_range_m";
  if (c.pixel_stride < 1) return "pixel_stride must be >= 1";
  return {};
}

RayContext make_context(const VoxelGrid& grid, const Vec3d& origin,
                        const IntegrationConfig& config) {
  const double r = grid.resolution();
  const double hair = 1e-6 * r;
  const VoxelKey lo = grid.extent_min_key(), hi = grid.extent_max_key();
  RayContext c{origin,
               grid.inv_resolution(),
               config.max_range_m,
               config.min_range_m,
               Vec3d(lo.x * r + hair, lo.y * r + hair, lo.z * r + hair),
               Vec3d((hi.x + 1) * r - hair, (hi.y + 1) * r - hair, (hi.z + 1) * r - hair),
               false};
  c.origin_inside =
      (origin.array() >= c.box_lo.array()).all() && (origin.array() <= c.box_hi.array()).all();
  return c;
}

}  // namespace

const char* to_string(IntegrationStatus s) {
  switch (s) {
    case IntegrationStatus::kOk:
      return "ok";
    case IntegrationStatus::kInvalidPose:
      return "invalid pose";
    case IntegrationStatus::kInvalidIntrinsics:
      return "invalid intrinsics";
    case IntegrationStatus::kInvalidImage:
      return "invalid image";
    case IntegrationStatus::kInvalidConfig:
      return "invalid config";
    case IntegrationStatus::kMemoryCapExceeded:
      return "memory cap exceeded";
  }
  return "?";
}

IntegrationResult integrate_depth(VoxelGrid& grid, const cv::Mat& depth_m,
                                  const PinholeIntrinsics& K, const Pose& T_W_C,
                                  const IntegrationConfig& config) {
  if (const std::string e = check_config(config); !e.empty())
    return reject(IntegrationStatus::kInvalidConfig, e);
  if (!is_finite(T_W_C))
    return reject(IntegrationStatus::kInvalidPose, "T_W_C has non-finite entries");
  if (!is_rigid(T_W_C))
    return reject(IntegrationStatus::kInvalidPose,
                  "T_W_C is not a rigid transform (rotation not orthonormal)");
  if (!K.valid())
    return reject(IntegrationStatus::kInvalidIntrinsics,
                  "intrinsics must be finite with fx, fy > 0 and a positive size");
  if (depth_m.empty()) return reject(IntegrationStatus::kInvalidImage, "depth image is empty");
  if (depth_m.type() != CV_32FC1)
    return reject(
        IntegrationStatus::kInvalidImage,
        "depth image must be CV_32FC1 metres, got type " + std::to_string(depth_m.type()));
  if (depth_m.cols != K.width || depth_m.rows != K.height)
    return reject(IntegrationStatus::kInvalidImage,
                  "depth image is " + std::to_string(depth_m.cols) + "x" +
                      std::to_string(depth_m.rows) + " but the intrinsics are for " +
                      std::to_string(K.width) + "x" + std::to_string(K.height));

  const int stride = config.pixel_stride;
  const integration::DepthScan scan{depth_m,
                                    K,
                                    T_W_C.linear(),
                                    stride,
                                    (depth_m.cols + stride - 1) / stride,
                                    (depth_m.rows + stride - 1) / stride,
                                    make_context(grid, T_W_C.translation(), config),
                                    T_W_C.translation() * grid.inv_resolution()};
  if (std::optional<IntegrationResult> result = integration::integrate_dense(grid, scan))
    return std::move(*result);
  return integration::integrate_tiles(grid, scan);
}

IntegrationResult integrate_points(VoxelGrid& grid, std::span<const Vec3d> points_W,
                                   const Vec3d& origin_W, const IntegrationConfig& config) {
  if (const std::string e = check_config(config); !e.empty())
    return reject(IntegrationStatus::kInvalidConfig, e);
  if (!origin_W.allFinite())
    return reject(IntegrationStatus::kInvalidPose, "sensor origin is not finite");
  return integration::integrate_rays(grid, make_context(grid, origin_W, config), points_W);
}

}  // namespace vsep
