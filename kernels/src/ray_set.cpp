#include "vsep/kernels/ray_set.hpp"

// The ray set's covering bound and its construction (moved here from ray_set.hpp, issue 21).
//
// Why it covers (the bound). A voxel of side r contains the ball of radius r/2 around its
// centre c. If some ray direction u makes an angle θ with the direction of c, the ray passes
// at distance |c| sin θ from c, at the ray parameter t = |c| cos θ <= |c|. So if every
// direction in the field of view has a ray within angle
//     R = asin(ρ / d_max),   ρ = 0.49 r   (r/2 with a 2 % margin against rounding),
// then every voxel with |c| <= d_max is entered by a ray of length d_max: the ray's
// distance to c is at most |c| sin R <= ρ < r/2. R is the required covering radius of the
// direction set on the unit sphere; it is about r / (2 d_max), 0.0218 rad at Table I.
//
// How it is built (and why the covering radius is R). Directions are parametrised by
// azimuth α about the camera y axis and elevation β from the camera x-z plane:
//     u(α, β) = (cos β sin α, sin β, cos β cos α)   (optical frame: x right, y down, z fwd).
// The frustum is |α| <= a_h/2 and |tan β| <= tan(a_v/2) cos α, so |β| <= a_v/2. Rays lie on
// rows of constant elevation β_j spaced Δβ, each row with its own azimuth spacing Δα_j. For
// a direction P = (α, β) take the row j with |β - β_j| <= Δβ/2 and on it the node Q with
// |α - α_k| <= Δα_j/2. The haversine formula on this latitude-longitude chart is exact:
//     sin²(∠PQ/2) = sin²((β - β_j)/2) + cos β cos β_j sin²((α - α_k)/2)
//                <= sin²(Δβ/4) + c_j sin²(Δα_j/4),   c_j = cos β_j max_{β in band j} cos β.
// Δβ is chosen so that sin²(Δβ/4) <= sin²(R/2)/2, and Δα_j so that the sum is <= sin²(R/2):
// hence ∠PQ <= R for every P in the frustum. Each row spans only the azimuths its band of
// elevations can reach, so the corners of the field of view cost no extra rays. The rows
// behave like a square lattice of spacing √2 R on the sphere: about Ω / (2 R²) rays for a
// field of view of solid angle Ω (Table I: Ω = 1.27 sr, R = 0.0218 rad, Ω / 2R² = 1338; the
// construction makes 1432 rays in 33 rows).
//

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace vsep {
namespace {

constexpr double kInscribedFraction = 0.49;  // ρ = 0.49 r: r/2 less 2 % against rounding
constexpr double kUnbounded = 1e300;

[[nodiscard]] double sin_sq_half(double a) {
  const double s = std::sin(0.5 * a);
  return s * s;
}

/// Largest angle x with sin²(x/2) <= v (v in [0, 1]).
[[nodiscard]] double inv_sin_sq_half(double v) {
  return 2.0 * std::asin(std::sqrt(std::clamp(v, 0.0, 1.0)));
}

}  // namespace

uint32_t RaySet::EdgeTable::find(double v) const {
  const double f = (v - lo) * inv_bin;
  const std::size_t n = bins.size();
  const std::size_t bin =
      f <= 0.0 ? 0 : (f >= static_cast<double>(n - 1) ? n - 1 : static_cast<std::size_t>(f));
  uint32_t k = bins[bin];
  // A bin holds at most one edge; values below the table's range stay in interval 0 and
  // values above it in the last interval.
  if (k < edges.size() && v >= edges[k]) ++k;
  return k;
}

uint32_t RaySet::owner(const Vec3d& d_C) const {
  const uint32_t row = row_table_.find(d_C.y() / d_C.norm());
  return row_first_[row] + col_tables_[row].find(d_C.x() / d_C.z());
}

RaySet::RaySet(const CameraModel& camera, double resolution_m) {
  validate(camera, "RaySet camera");
  if (!std::isfinite(resolution_m) || resolution_m <= 0.0 ||
      resolution_m >= 0.5 * camera.max_range_m)
    throw std::invalid_argument(
        "RaySet: resolution_m must be finite, > 0 and < max_range_m / 2, got " +
        std::to_string(resolution_m));
  inscribed_radius_m_ = kInscribedFraction * resolution_m;
  length_m_ = camera.max_range_m;
  covering_radius_rad_ = std::asin(inscribed_radius_m_ / length_m_);

  const double A = 0.5 * camera.fov_horizontal_rad;  // max |α|
  const double B = 0.5 * camera.fov_vertical_rad;    // max |β| (at α = 0)
  const double tan_v = std::tan(B);
  const double budget = sin_sq_half(covering_radius_rad_);  // sin²(R/2)

  // Rows: sin²(Δβ/4) <= budget / 2.
  const double dbeta_max = 2.0 * inv_sin_sq_half(0.5 * budget);
  const auto m = static_cast<std::size_t>(std::max(1.0, std::ceil(2.0 * B / dbeta_max)));
  const double dbeta = 2.0 * B / static_cast<double>(m);
  const double row_term = sin_sq_half(0.5 * dbeta);  // sin²(Δβ/4)
  rows_ = m + 1;

  // Azimuth reachable at elevation β: |tan β| <= tan_v cos α.
  auto alpha_max = [&](double beta) {
    const double c = std::abs(std::tan(beta)) / tan_v;
    return c <= std::cos(A) ? A : std::acos(std::min(1.0, c));
  };

  // Bins half as wide as the narrowest interval hold at most one edge each.
  auto make_table = [](std::vector<double> edges, double min_gap) {
    EdgeTable t;
    t.edges = std::move(edges);
    if (t.edges.empty()) {
      t.bins.assign(1, 0);
      return t;
    }
    const double bin = 0.5 * min_gap;
    t.lo = t.edges.front() - bin;
    const auto n = static_cast<std::size_t>(std::ceil((t.edges.back() + bin - t.lo) / bin)) + 1;
    t.inv_bin = 1.0 / bin;
    t.bins.resize(n);
    uint32_t k = 0;
    for (std::size_t b = 0; b < n; ++b) {
      const double v = t.lo + static_cast<double>(b) * bin;
      while (k < t.edges.size() && v >= t.edges[k])
        ++k;
      t.bins[b] = k;
    }
    return t;
  };
  std::vector<double> row_edges;
  double min_row_gap = 2.0;

  const Eigen::Matrix3d R_B_C = camera_mount(camera.pitch_down_rad).linear();
  for (std::size_t j = 0; j <= m; ++j) {
    const double beta_j = -B + static_cast<double>(j) * dbeta;
    const double lo = std::max(-B, beta_j - 0.5 * dbeta);
    const double hi = std::min(B, beta_j + 0.5 * dbeta);
    const double beta_near = (lo <= 0.0 && hi >= 0.0) ? 0.0 : std::min(std::abs(lo), std::abs(hi));
    const double A_j = alpha_max(beta_near);  // widest azimuth range in the band
    const double c_j = std::cos(beta_j) * std::cos(beta_near);
    const double dalpha_max = 2.0 * inv_sin_sq_half((budget - row_term) / c_j);
    const auto n = static_cast<std::size_t>(std::max(1.0, std::ceil(2.0 * A_j / dalpha_max)));
    const double dalpha = 2.0 * A_j / static_cast<double>(n);
    // Cell bounds; the outermost rows and columns extend to everything beyond them.
    const double sb_lo = j == 0 ? -kUnbounded : std::sin(beta_j - 0.5 * dbeta);
    const double sb_hi = j == m ? kUnbounded : std::sin(beta_j + 0.5 * dbeta);
    if (j < m) {
      row_edges.push_back(sb_hi);
      if (j > 0) min_row_gap = std::min(min_row_gap, sb_hi - sb_lo);
    }
    row_first_.push_back(static_cast<uint32_t>(directions_C_.size()));
    std::vector<double> col_edges;
    double min_col_gap = kUnbounded;
    for (std::size_t k = 0; k <= n; ++k) {
      const double alpha = -A_j + static_cast<double>(k) * dalpha;
      const Vec3d u_C(std::cos(beta_j) * std::sin(alpha), std::sin(beta_j),
                      std::cos(beta_j) * std::cos(alpha));
      directions_C_.push_back(u_C);
      directions_B_.push_back(R_B_C * u_C);
      const double ta_lo = k == 0 ? -kUnbounded : std::tan(alpha - 0.5 * dalpha);
      const double ta_hi = k == n ? kUnbounded : std::tan(alpha + 0.5 * dalpha);
      cells_.push_back({sb_lo, sb_hi, ta_lo, ta_hi});
      if (k < n) {
        col_edges.push_back(ta_hi);
        if (k > 0) min_col_gap = std::min(min_col_gap, ta_hi - ta_lo);
      }
    }
    if (min_col_gap == kUnbounded) min_col_gap = 1.0;  // at most two columns
    col_tables_.push_back(make_table(std::move(col_edges), min_col_gap));
  }
  if (m <= 1) min_row_gap = 1.0;
  row_table_ = make_table(std::move(row_edges), min_row_gap);
  if (directions_C_.size() >= (std::size_t{1} << 21))
    throw std::invalid_argument(
        "RaySet: more than 2^21 rays; increase resolution_m or reduce max_range_m");
}

}  // namespace vsep
