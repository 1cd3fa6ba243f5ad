#pragma once
// A fixed set of ray directions per camera model and map resolution, generated once, fine
// enough that every voxel whose centre lies in the frustum is passed through by at least one
// ray of length d_max (when nothing occludes it). The ray-march exploration kernel (kRays,
// gains.hpp) marches these rays. Directions are unit vectors in the camera optical frame
// (x right, y down, z forward) and in the body frame (the mount pitch applied).
//
// The bound: every direction in the field of view lies within the covering radius
// R = asin(ρ / d_max), ρ = 0.49 r, of some ray, so every voxel with |c| <= d_max is entered
// (R is about r / (2 d_max), 0.0218 rad at Table I: 1432 rays in 33 rows). Rays lie on rows of
// constant elevation, each row with its own azimuth spacing. The proof and the construction
// are at the top of src/ray_set.cpp.
//
// Cells. The same construction partitions the field of view: ray (j, k) owns the
// directions with β in its row's band [β_j - Δβ/2, β_j + Δβ/2) and α in
// [α_k - Δα_j/2, α_k + Δα_j/2) (the outermost rows and columns extended to cover everything).
// Every direction lies in exactly one cell, and the cell's ray is within R of it. owner(d)
// returns that ray. (The exploration kernel used to decide each voxel by its owner ray alone;
// it now decides by any ray that provably sees it, or by the voxel's own line of sight,
// src/gains/ray_march.cpp, and needs only the covering property.)
//
// tests/test_gains_rays.cpp checks the covering radius by dense sampling and checks that
// every voxel centre in the frustum is reached by the rays in an empty map.
//
// Threading: immutable after construction; share freely between threads.

#include <cstddef>
#include <cstdint>
#include <vector>

#include "vsep/kernels/frustum.hpp"

namespace vsep {

class RaySet {
 public:
  /// Throws std::invalid_argument for an invalid camera or a resolution that is not finite,
  /// not positive, or not below the range (r < d_max / 2).
  RaySet(const CameraModel& camera, double resolution_m);

  [[nodiscard]] std::size_t size() const { return directions_C_.size(); }
  /// Unit direction of ray i in the camera optical frame.
  [[nodiscard]] const Vec3d& direction_C(std::size_t i) const { return directions_C_[i]; }
  /// Unit direction of ray i in the body frame (the mount pitch applied); rotate by the yaw
  /// for the world frame.
  [[nodiscard]] const Vec3d& direction_B(std::size_t i) const { return directions_B_[i]; }
  [[nodiscard]] const std::vector<Vec3d>& directions_B() const { return directions_B_; }

  /// Ray i's cell: the camera-frame directions d with sin β = d_y / |d| in
  /// [sin_beta_lo, sin_beta_hi) and tan α = d_x / d_z in [tan_alpha_lo, tan_alpha_hi), d_z > 0.
  struct Cell {
    double sin_beta_lo, sin_beta_hi;
    double tan_alpha_lo, tan_alpha_hi;
  };
  [[nodiscard]] const Cell& cell(std::size_t i) const { return cells_[i]; }
  /// Whether camera-frame direction d_C (any length, d_C.z() > 0) lies in ray i's cell.
  [[nodiscard]] bool in_cell(std::size_t i, const Vec3d& d_C) const {
    const Cell& c = cells_[i];
    const double n = d_C.norm();
    return d_C.y() >= c.sin_beta_lo * n && d_C.y() < c.sin_beta_hi * n &&
           d_C.x() >= c.tan_alpha_lo * d_C.z() && d_C.x() < c.tan_alpha_hi * d_C.z();
  }

  /// The ray whose cell holds camera-frame direction d_C (d_C.z() > 0), found with lookup
  /// tables. At a cell boundary rounding may pick either neighbour; both are within R of
  /// d_C, so the coverage argument holds for the returned ray.
  [[nodiscard]] uint32_t owner(const Vec3d& d_C) const;

  /// R: every direction in the field of view lies within this angle of some ray.
  [[nodiscard]] double covering_radius_rad() const { return covering_radius_rad_; }
  /// ρ: the ray set reaches every voxel whose inscribed ball of radius ρ lies within range.
  [[nodiscard]] double inscribed_radius_m() const { return inscribed_radius_m_; }
  [[nodiscard]] double length_m() const { return length_m_; }
  [[nodiscard]] std::size_t rows() const { return rows_; }

 private:
  std::vector<Vec3d> directions_C_;
  std::vector<Vec3d> directions_B_;
  std::vector<Cell> cells_;
  // Lookup of owner(): per table, the edges between consecutive intervals and, per bin
  // narrower than the narrowest interval, the interval at the bin's low end.
  struct EdgeTable {
    std::vector<double> edges;  // upper edge of interval k, ascending
    std::vector<uint32_t> bins;
    double lo = 0.0, inv_bin = 0.0;
    [[nodiscard]] uint32_t find(double v) const;
  };
  EdgeTable row_table_;                // sin β -> row
  std::vector<EdgeTable> col_tables_;  // per row: tan α -> column
  std::vector<uint32_t> row_first_;    // per row: index of its first ray
  double covering_radius_rad_ = 0.0;
  double inscribed_radius_m_ = 0.0;
  double length_m_ = 0.0;
  std::size_t rows_ = 0;
};

}  // namespace vsep
