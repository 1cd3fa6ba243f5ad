#pragma once
// Internal to the gain kernels (kernels/src/gains/): GainEvaluator::Impl and PreparedGrid::Data,
// shared by the kernels' translation units (one per algorithm: ray_march.cpp, shadow_scan.cpp,
// saliency_walk.cpp) and the dispatch (dispatch.cpp). The kernels' member templates are
// instantiated in their own files for the two class sources (const DenseClasses and
// AccessorClasses); dispatch.cpp calls them once per viewpoint.
//
// Inlining. Split into one file per kernel, each translation unit is smaller, and GCC then
// inlined helpers it had kept out of line in the single gains.cpp (called once per unit now, or
// within a larger growth budget): the rare tie fallback of the saliency walk, the shadow scan's
// splat and row-end lambdas, distance_to_box, BucketBalls::cull. The kernels grew, and the hot
// loops ran more instructions (callgrind: shadow scan +4 %, saliency walk +1 %). Those helpers
// are marked noinline ("out of line as in gains.cpp") so that the code generated is that of the
// single file again (bench/README.md, "Issue 21").

#include <tbb/enumerable_thread_specific.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <stdexcept>
#include <string>

#include "classes.hpp"
#include "indices.hpp"
#include "vsep/kernels/gains.hpp"

namespace vsep {

constexpr int kStampMargin = 2;              // voxels beyond ceil(d_max / r) in the visited cube
constexpr double kMaxRangeInVoxels = 256.0;  // d_max / r; a cube is then 517^3 x 4 B (two
                                             // per thread once it computes a saliency gain
                                             // on the hash map)

/// Distance from p to the box (0 inside).
// Out of line as in gains.cpp (see "Inlining" above).
[[gnu::noinline]] inline double distance_to_box(const Vec3d& p, const Aabb& box) {
  const Vec3d below = (box.min - p).cwiseMax(0.0);
  const Vec3d above = (p - box.max).cwiseMax(0.0);
  return (below + above).norm();
}

struct GainEvaluator::Impl {
  explicit Impl(const GainConfig& c)
      : config(c),
        rays(c.camera, c.resolution_m),
        R_B_C(camera_mount(c.camera.pitch_down_rad).linear()),
        half(static_cast<int>(std::ceil(c.camera.max_range_m / c.resolution_m)) + kStampMargin),
        side(2 * half + 1),
        scratch([this] {
          GainScratch s;
          s.stamps.assign(static_cast<std::size_t>(side) * static_cast<std::size_t>(side) *
                              static_cast<std::size_t>(side),
                          0u);
          s.dir_W.resize(rays.size());
          s.inv_dir.resize(rays.size());
          s.t_end_m.resize(rays.size());
          s.min_depth.resize(static_cast<std::size_t>(image_w) * static_cast<std::size_t>(image_h));
          s.blocker.resize(s.min_depth.size());
          return s;
        }) {}

  /// The shadow scan's image: the camera's image plane (tangent coordinates u = x_C / z_C in
  /// [-tan(a_h/2), tan(a_h/2)], v = y_C / z_C) in pixels of kPixelVoxelAngles times the angle
  /// a voxel subtends at d_max (r / d_max), at most kMaxImageSide per side. Pixel sizes of 0.5,
  /// 1, 2 and 3 measured 466 k, 429 k, 418 k, 416 k instructions per viewpoint on
  /// box_room_half (callgrind, an earlier version of the splat): coarse pixels cost walks,
  /// fine ones the splat's writes; 21 x 12 pixels at Table I and r = 0.2 m.
  static constexpr double kPixelVoxelAngles = 2.0;
  static constexpr int kMaxImageSide = 256;
  static int image_side(double half_extent, double resolution_m, double range_m) {
    const double pixel = kPixelVoxelAngles * resolution_m / range_m;
    return std::clamp(static_cast<int>(std::ceil(2.0 * half_extent / pixel)), 1, kMaxImageSide);
  }

  void check(const VoxelGrid& grid) const {
    if (std::abs(grid.resolution() - config.resolution_m) > 1e-9 * config.resolution_m)
      throw std::invalid_argument(
          "GainEvaluator: grid resolution " + std::to_string(grid.resolution()) +
          " m differs from GainConfig.resolution_m " + std::to_string(config.resolution_m) + " m");
  }

  /// Viewpoints that cannot see any voxel of the grid (and would overflow keys).
  bool sees_nothing(const VoxelGrid& grid, const State4& xi) const {
    return !xi.position.allFinite() || !std::isfinite(xi.yaw_rad) ||
           distance_to_box(xi.position, grid.extent()) > config.camera.max_range_m;
  }

  template <class Classes>
  ExplorationCounts exploration(const VoxelGrid& grid, Classes& classes, const State4& xi,
                                GainScratch& s) const;
  /// class_mask: bit c set to count class c (the others are skipped, counted 0).
  template <class Classes>
  ExplorationCounts exploration_scan(const VoxelGrid& grid, Classes& classes,
                                     const OccupiedIndex& occupied, const State4& xi,
                                     GainScratch& s, uint32_t class_mask) const;
  /// Classes whose weight is not 0: the only ones a gain needs counted.
  [[nodiscard]] uint32_t weighted_classes() const;
  template <class Classes>
  double saliency(const VoxelGrid& grid, Classes& classes, const State4& xi,
                  const SalientIndex& salient, GainScratch& s) const;

  GainConfig config;
  RaySet rays;
  Eigen::Matrix3d R_B_C;  // camera mount
  int half;               // visited cube: keys within ±half of the viewpoint's key
  int side;
  double tan_h = std::tan(0.5 * config.camera.fov_horizontal_rad);
  double tan_v = std::tan(0.5 * config.camera.fov_vertical_rad);
  int image_w = image_side(tan_h, config.resolution_m, config.camera.max_range_m);
  int image_h = image_side(tan_v, config.resolution_m, config.camera.max_range_m);
  mutable tbb::enumerable_thread_specific<GainScratch> scratch;
  bool check_every_count = false;  // GainEvaluatorTestAccess
};

struct PreparedGrid::Data {
  explicit Data(const VoxelGrid& g);  // prepared_grid.cpp
  const VoxelGrid* grid;
  DenseClasses classes;
  SalientIndex salient;
  OccupiedIndex occupied;
};

}  // namespace vsep
