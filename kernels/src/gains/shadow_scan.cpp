// The default exploration kernel (GainConfig::exploration_kernel = kShadowScan): every voxel
// whose centre is in the frustum and in V^E visited once, decided by a conservative depth bound
// or by its own line of sight, the definition exactly. The alternative kernel is the ray march
// (ray_march.cpp). The whole scan is one function template, so that its per-voxel helpers
// (line_of_sight.hpp) inline into it; that is why this file is longer than the others.

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <limits>
#include <optional>
#include <type_traits>

#include "evaluator_impl.hpp"
#include "line_of_sight.hpp"

namespace vsep {
namespace {

// The shadow scan's certain occlusion: a line of sight through a voxel shrunk by this much
// (relative to r) passes through its inside by far more than the walk's rounding.
constexpr double kBlockerMargin = 1e-6;

}  // namespace

// The shadow scan: every voxel whose centre is in the frustum and in V^E is visited once, row
// by row, and decided by a bound or by its own line of sight.
//
// The bound. Before the scan, every occupied voxel B that can meet the frustum within d_max
// is splatted into a small image of the camera's tangent plane, with the 4^3 brick it lies in
// where the brick's box is in front of the camera, else alone: over the pixels the projection
// covers (a conservative rectangle, below; the whole image when B's bounding ball is not in
// front of the camera), the image keeps at most the least distance d(B) from the camera to
// B's box. If the line of sight to a voxel k (vsep::traverse from o to the centre c) is
// blocked by an occupied B != k, the segment o -> c passes through B at some distance
// s < |c - o| from o, so d(B) <= s, and the direction of c lies in B's projection, so in a
// pixel B covers. Hence when |c - o| <= the image's value at c's pixel, no occupied voxel
// other than k lies on the line of sight and k is visible without a walk (the stored value is
// rounded down, below, by far more than float's and the coordinates' rounding). Every other
// voxel takes the reference's own walk from o (line_of_sight_clear: the same cells in the same
// order, exact edge crossings included, which viewpoints on the voxel lattice make common). So
// the counts are the definition's, bit for bit; the bound only saves walks and reads.
//
// Certain occlusion. A walk that ends blocked stores its blocking voxel B for its pixel. A
// later voxel k != B of that pixel whose segment o -> c meets B shrunk by kBlockerMargin
// (segment_meets_cube, a separating-axis test) is blocked without a walk: the segment passes
// through B's inside, by far more than the walk's rounding, so the walk enters B, and it
// does so before k, which it enters last (c is in k, and k and B do not overlap); B is
// occupied, so the walk would return blocked. Behind walls most walks end so, at the wall
// voxel that blocked a neighbour.
//
// GainEvaluatorTestAccess::check_every_count turns the bound and the certain occlusion off,
// and the counts must not change (tests/test_gains_maps.cpp). An occupied target always takes
// the walk or the blocker test (its own box is in the image, nearer than c). (Starting the walks at
// the bound, where no occupied voxel can lie, would halve their steps, but not bit for bit: the
// DDA's state there is not the one the reference reaches by its additions, and at exact ties the
// cells differ.)
//
// Cost: one visit per voxel of the frustum (per row, the interval of centres inside is solved
// from the four side planes and the range sphere and its ends checked with Frustum::contains;
// where the solution is not reliable, every centre is checked), a splat per brick of
// occluders near the frustum (per occluder in the bricks that reach behind the camera), and a
// walk per voxel behind the nearest occluder of its pixel. Voxels of a class with weight 0 are
// skipped when only the gain is wanted (class_mask).

template <class Classes>
ExplorationCounts GainEvaluator::Impl::exploration_scan(const VoxelGrid& grid, Classes& classes,
                                                        const OccupiedIndex& occupied,
                                                        const State4& xi, GainScratch& s,
                                                        uint32_t class_mask) const {
  ExplorationCounts counts;
  if (sees_nothing(grid, xi) || class_mask == 0) return counts;
  const Frustum frustum(config.camera, R_B_C, xi);
  const Vec3d& o = xi.position;
  const double r = grid.resolution();
  const double range = config.camera.max_range_m;
  const Eigen::Matrix3d Rt = frustum.R_W_C().transpose();  // world -> camera axes
  const int w = image_w, h = image_h;
  const double su = w / (2.0 * tan_h), sv = h / (2.0 * tan_v);  // pixels per tangent unit
  float* const depth = s.min_depth.data();
  std::fill(depth, depth + static_cast<std::ptrdiff_t>(w) * h,
            std::numeric_limits<float>::infinity());

  // Splat the occluders, a brick (OccupiedIndex::Bucket) at a time where it can be: a box
  // entirely in front of the camera (every corner at z_C > 0) projects into the convex hull of
  // its eight projected corners, so into their bounding rectangle, and the brick's box is
  // splatted there with its own least distance, which is at most each of its voxels'. A brick
  // with a corner less than half a voxel diagonal in front of the camera plane is splatted
  // voxel by voxel (so are the corners' projections far from rounding): each voxel's bounding
  // ball (radius R = √3 r / 2, centre q in camera coordinates, q_z > R) projects into the
  // rectangle |u - q_x/q_z| <= du, |v - q_y/q_z| <= dv with du = R sqrt(q_x² + q_z²) /
  // (q_z (q_z - R)) (for a point q + δ, |δ| <= R: u - q_x/q_z = (δ_x q_z - q_x δ_z) /
  // (q_z (q_z + δ_z)), Cauchy-Schwarz above, q_z + δ_z >= q_z - R below), dv alike; a ball not
  // in front of the camera covers the whole image. Either way the image's value is at most the
  // distance to every occupied box over the pixels it covers, which is all the bound below
  // needs. A brick's rectangle is not everywhere tighter than its voxels' own splats (it also
  // covers the gaps of a sparse brick, at the brick's least distance), but on the benchmark
  // maps it is much cheaper and the walks fell by about 10 % (bench/README.md, round 7).
  // Rectangles are widened by kSplatPad pixels against rounding.
  const double half_r = 0.5 * r, half_diag = 0.5 * std::sqrt(3.0) * r;
  constexpr double kSplatPad = 1e-6;
  const double nh = 1.0 / std::sqrt(1.0 + tan_h * tan_h), nv = 1.0 / std::sqrt(1.0 + tan_v * tan_v);
  const double reach_sq = (range + half_diag) * (range + half_diag);
  const double reach_h = half_diag / nh, reach_v = half_diag / nv;  // the side planes' margins
  // Rows of Rt as scalars (this loop runs per occluder).
  const double r00 = Rt(0, 0), r01 = Rt(0, 1), r02 = Rt(0, 2), r10 = Rt(1, 0), r11 = Rt(1, 1),
               r12 = Rt(1, 2), r20 = Rt(2, 0), r21 = Rt(2, 1), r22 = Rt(2, 2);
  // Keeps the distance dist, rounded down by 1e-6 relative (far more than float's rounding)
  // and by an absolute margin far above the rounding of the coordinate differences it was
  // computed from, as the least over the pixels of [fx0, fx1] x [fy0, fy1] (pixel units of
  // t = u + tan: floor(t s), clamped to the image), unless the rectangle is off the image.
  // The absolute margin matters when o lies on the box of an occupied voxel: the computed
  // distance can then be 1e-16 m instead of 0, and the walks would skip the voxels they enter
  // at t = 0 (tests/test_gains.cpp, SparseBricks...: o on a brick's corner).
  const double splat_margin_m = 1e-9 * (1.0 + range + o.cwiseAbs().maxCoeff());
  // Out of line as in gains.cpp (evaluator_impl.hpp, "Inlining"), as is `inside` below.
  auto splat = [&](double fx0, double fx1, double fy0, double fy1, double dist)
      __attribute__((noinline)) {
    if (fx1 < 0.0 || fy1 < 0.0 || fx0 >= w || fy0 >= h) return;  // (NaN does not occur)
    const auto d = static_cast<float>(std::max(dist * (1.0 - 1e-6) - splat_margin_m, 0.0));
    const int x0 = fx0 <= 0.0 ? 0 : static_cast<int>(fx0);
    const int x1 = static_cast<int>(std::min(fx1, w - 1.0));
    const int y0 = fy0 <= 0.0 ? 0 : static_cast<int>(fy0);
    const int y1 = static_cast<int>(std::min(fy1, h - 1.0));
    float* row = depth + static_cast<std::ptrdiff_t>(y0) * w;
    for (int y = y0; y <= y1; ++y, row += w)
      for (int x = x0; x <= x1; ++x)
        row[x] = std::min(row[x], d);
  };
  const Vec3d* const centres = occupied.centres.data();
  // A voxel on a line of sight within the frustum has its box in the frustum (convex): only
  // the bricks whose ball may meet it.
  const std::size_t n_bricks = occupied.balls.cull(frustum, s.kept);
  for (std::size_t kb = 0; kb < n_bricks; ++kb) {
    const OccupiedIndex::Bucket& bucket = occupied.buckets[s.kept[kb]];
    const double d_brick = distance_to_box(o, bucket.box);
    if (d_brick > range) continue;  // it can only block beyond d_max
    const Vec3d lo_o = bucket.box.min - o, hi_o = bucket.box.max - o;  // relative to o
    // The corners' camera coordinates: the sum of one term per axis, either end of the box.
    const double ex[2][3] = {{r00 * lo_o.x(), r10 * lo_o.x(), r20 * lo_o.x()},
                             {r00 * hi_o.x(), r10 * hi_o.x(), r20 * hi_o.x()}};
    const double ey[2][3] = {{r01 * lo_o.y(), r11 * lo_o.y(), r21 * lo_o.y()},
                             {r01 * hi_o.y(), r11 * hi_o.y(), r21 * hi_o.y()}};
    const double ez[2][3] = {{r02 * lo_o.z(), r12 * lo_o.z(), r22 * lo_o.z()},
                             {r02 * hi_o.z(), r12 * hi_o.z(), r22 * hi_o.z()}};
    double corner_z[8];
    double qz_min = std::numeric_limits<double>::infinity();
    for (int corner = 0; corner < 8; ++corner) {
      corner_z[corner] = ex[corner & 1][2] + ey[corner >> 1 & 1][2] + ez[corner >> 2][2];
      qz_min = std::min(qz_min, corner_z[corner]);
    }
    if (qz_min > half_diag) {
      double umin = std::numeric_limits<double>::infinity(), umax = -umin, vmin = umin,
             vmax = -umin;
      for (int corner = 0; corner < 8; ++corner) {
        const double *px = ex[corner & 1], *py = ey[corner >> 1 & 1], *pz = ez[corner >> 2];
        const double inv_z = 1.0 / corner_z[corner];
        const double u = (px[0] + py[0] + pz[0]) * inv_z, v = (px[1] + py[1] + pz[1]) * inv_z;
        umin = std::min(umin, u), umax = std::max(umax, u);
        vmin = std::min(vmin, v), vmax = std::max(vmax, v);
      }
      splat((umin + tan_h) * su - kSplatPad, (umax + tan_h) * su + kSplatPad,
            (vmin + tan_v) * sv - kSplatPad, (vmax + tan_v) * sv + kSplatPad, d_brick);
      continue;
    }
    for (uint32_t j = bucket.begin; j < bucket.end; ++j) {
      // Frustum::may_intersect_ball on the voxel's ball, in camera coordinates.
      const double wx = centres[j].x() - o.x(), wy = centres[j].y() - o.y(),
                   wz = centres[j].z() - o.z();
      if (wx * wx + wy * wy + wz * wz > reach_sq) continue;
      const double qz = r20 * wx + r21 * wy + r22 * wz;
      const double qx = r00 * wx + r01 * wy + r02 * wz;
      if (tan_h * qz - qx < -reach_h || tan_h * qz + qx < -reach_h) continue;
      const double qy = r10 * wx + r11 * wy + r12 * wz;
      if (tan_v * qz - qy < -reach_v || tan_v * qz + qy < -reach_v) continue;
      const double bx = std::max(std::abs(wx) - half_r, 0.0),
                   by = std::max(std::abs(wy) - half_r, 0.0),
                   bz = std::max(std::abs(wz) - half_r, 0.0);
      const double d_box_sq = bx * bx + by * by + bz * bz;        // from o to the voxel's box
      if (d_box_sq > range * range) continue;                     // it can only block beyond d_max
      double fx0 = 0.0, fx1 = w - 1.0, fy0 = 0.0, fy1 = h - 1.0;  // the whole image
      if (qz > 1.01 * half_diag) {
        const double inv_z = 1.0 / qz;
        const double k = half_diag * inv_z / (qz - half_diag);
        const double uc = qx * inv_z + tan_h, vc = qy * inv_z + tan_v;
        const double du = k * std::sqrt(qx * qx + qz * qz), dv = k * std::sqrt(qy * qy + qz * qz);
        fx0 = (uc - du) * su - kSplatPad, fx1 = (uc + du) * su + kSplatPad;
        fy0 = (vc - dv) * sv - kSplatPad, fy1 = (vc + dv) * sv + kSplatPad;
      }
      splat(fx0, fx1, fy0, fy1, std::sqrt(d_box_sq));
    }
  }

  // Scan the frustum's voxels inside V^E, as the reference enumerates them (centres in the
  // frustum's bounding box), a row along x at a time.
  const VoxelKey bmin = grid.bounds_min_key(), bmax = grid.bounds_max_key();
  const Aabb fbox = frustum.bounding_box();
  VoxelKey lo, hi;
  for (int i = 0; i < 3; ++i) {
    (&lo.x)[i] = std::max(static_cast<int32_t>(std::ceil(fbox.min[i] / r - 0.5)), (&bmin.x)[i]);
    (&hi.x)[i] = std::min(static_cast<int32_t>(std::floor(fbox.max[i] / r - 0.5)), (&bmax.x)[i]);
    if ((&lo.x)[i] > (&hi.x)[i]) return counts;
  }
  const double inv_r = grid.inv_resolution();
  const double range_sq = range * range;
  const bool walk_all = check_every_count;
  uint32_t n[3] = {0, 0, 0};
  // Rounding margins of the row intervals, relative to the size of the coordinates.
  constexpr double kRowEps = 1e-9, kBetaMin = 1e-3;
  const double row_eps = kRowEps * (1.0 + range + o.cwiseAbs().maxCoeff());  // m
  const double row_eps_sq = 2.0 * range * row_eps;                           // m²
  auto inside = [&](int32_t x, int32_t y, int32_t z) __attribute__((noinline)) {
    return frustum.contains(grid.center_of(VoxelKey{x, y, z}));
  };
  // A row's centres, relative to o, are (x, cy, cz) with camera coordinates q = x a + cy b +
  // cz e (a, b, e the columns of Rt). Inside the frustum: g_i . q >= 0 for the image plane and
  // the four side planes, i.e. alpha_i + beta_i x >= 0, and x^2 <= d^2 - cy^2 - cz^2.
  const Vec3d a = Rt.col(0), b = Rt.col(1), e = Rt.col(2);
  const Vec3d g[5] = {{0.0, 0.0, 1.0},
                      {-1.0, 0.0, tan_h},
                      {1.0, 0.0, tan_h},
                      {0.0, -1.0, tan_v},
                      {0.0, 1.0, tan_v}};
  double beta[5], inv_beta[5], gb[5], ge[5];
  for (int i = 0; i < 5; ++i) {
    beta[i] = g[i].dot(a);
    inv_beta[i] = beta[i] != 0.0 ? 1.0 / beta[i] : 0.0;
    gb[i] = g[i].dot(b);
    ge[i] = g[i].dot(e);
  }
  // The frustum lies in the pyramid of o and its four corners at depth d_max; a slice's rows
  // are limited to the y-extent of the pyramid's section, where its 8 edges cross the slice.
  Vec3d corner[4];
  for (int i = 0; i < 4; ++i)
    corner[i] = o + frustum.R_W_C() * Vec3d(((i & 1) != 0 ? tan_h : -tan_h) * range,
                                            ((i & 2) != 0 ? tan_v : -tan_v) * range, range);
  const Vec3d* const edges[8][2] = {{&o, &corner[0]},         {&o, &corner[1]},
                                    {&o, &corner[2]},         {&o, &corner[3]},
                                    {&corner[0], &corner[1]}, {&corner[1], &corner[3]},
                                    {&corner[3], &corner[2]}, {&corner[2], &corner[0]}};
  const uint8_t* const dense_cls = dense_classes(classes);
  // Per pixel, the voxel that blocked the last walk through it (none yet), and the half side
  // of the cube inside it that a line of sight must meet to be certainly blocked by it.
  constexpr int32_t kNoBlocker = std::numeric_limits<int32_t>::min();
  VoxelKey* const blocker = s.blocker.data();
  std::fill(blocker, blocker + static_cast<std::ptrdiff_t>(w) * h,
            VoxelKey{kNoBlocker, kNoBlocker, kNoBlocker});
  const double blocker_half = 0.5 * r * (1.0 - kBlockerMargin);
  // The viewpoint's half of every walk's set-up (dense classes only).
  std::optional<WalkStart> walk_start;
  if constexpr (std::is_same_v<std::remove_const_t<Classes>, DenseClasses>)
    walk_start.emplace(o, inv_r, classes);
  for (int32_t z = lo.z; z <= hi.z; ++z) {
    const double wz = (z + 0.5) * r, cz = wz - o.z();
    if (cz * cz > range_sq) continue;
    double ymin = std::numeric_limits<double>::infinity(), ymax = -ymin;
    for (const auto& edge : edges) {
      const Vec3d &p = *edge[0], &q = *edge[1];
      if ((p.z() - wz) * (q.z() - wz) > 0.0) continue;
      if (p.z() == q.z()) {
        ymin = std::min({ymin, p.y(), q.y()}), ymax = std::max({ymax, p.y(), q.y()});
      } else {
        const double y = p.y() + (wz - p.z()) / (q.z() - p.z()) * (q.y() - p.y());
        ymin = std::min(ymin, y), ymax = std::max(ymax, y);
      }
    }
    if (ymin > ymax) continue;
    // One row of margin each side: the rows' own intervals are exact.
    const int32_t y_first = std::max(lo.y, floor_to_int(ymin * inv_r - 0.5));
    const int32_t y_last = std::min(hi.y, ceil_to_int(ymax * inv_r - 0.5));
    for (int32_t y = y_first; y <= y_last; ++y) {
      const double cy = (y + 0.5) * r - o.y();
      // The camera coordinates of the row's centres are x a + q_row (relative to o): the
      // pixel of a voxel from one product instead of Rt (c - o). The two differ by rounding
      // only, a few ulp of |c - o|, and inside the frustum z_C >= |c - o| / sqrt(1 + tan_h² +
      // tan_v²), so the tangents differ by ~1e-15, far inside the splats' kSplatPad.
      const Vec3d q_row = cy * b + cz * e;
      const double rest = range_sq - cz * cz - cy * cy;
      if (rest < -row_eps_sq) continue;  // every centre of the row beyond d_max
      // The row's interval [xa, xb] of centres (relative to o) inside. A constraint nearly
      // parallel to the row (|beta| <= kBetaMin: -alpha / beta would be rounding noise; e.g. a
      // side plane at 45 degrees seen at a yaw of 90 degrees) or a row tangent to the sphere
      // cannot bound it reliably: then every centre of the interval the others give is tested
      // with Frustum::contains (check_all).
      bool check_all = rest < row_eps_sq, empty = false;
      const double root = std::sqrt(std::max(rest, 0.0));
      double xa = -root, xb = root;
      for (int i = 0; i < 5; ++i) {
        const double alpha = cy * gb[i] + cz * ge[i];
        if (beta[i] > kBetaMin) {
          xa = std::max(xa, -alpha * inv_beta[i]);
        } else if (beta[i] < -kBetaMin) {
          xb = std::min(xb, -alpha * inv_beta[i]);
        } else {  // alpha + beta x moves by at most |beta| d_max along the row within range
          const double slack = std::abs(beta[i]) * range + row_eps;
          if (alpha < -slack)
            empty = true;
          else if (alpha <= slack)
            check_all = true;
        }
      }
      // (With check_all set by a tangent sphere, sqrt's rounding may exceed row_eps: no skip.)
      if (empty || (!check_all && xa > xb + row_eps)) continue;
      // Otherwise centres inside [xa, xb] by more than row_eps are inside (the two computations
      // differ by rounding, ~1e-16 of the coordinates' size over |beta| >= kBetaMin), and
      // Frustum::contains decides the ends, which is exact because the centres inside form an
      // interval (the frustum is convex).
      auto cx = [&](int32_t x) { return (x + 0.5) * r - o.x(); };
      int32_t x0 = std::max(lo.x, ceil_to_int((xa + o.x()) * inv_r - 0.5));
      int32_t x1 = std::min(hi.x, floor_to_int((xb + o.x()) * inv_r - 0.5));
      if (check_all) {
        x0 = std::max(lo.x, x0 - 1), x1 = std::min(hi.x, x1 + 1);
      } else {
        while (x0 <= x1 && cx(x0) < xa + row_eps && !inside(x0, y, z))
          ++x0;
        while (x1 >= x0 && cx(x1) > xb - row_eps && !inside(x1, y, z))
          --x1;
        while (x0 > lo.x && cx(x0 - 1) >= xa - row_eps && inside(x0 - 1, y, z))
          --x0;
        while (x1 < hi.x && cx(x1 + 1) <= xb + row_eps && inside(x1 + 1, y, z))
          ++x1;
      }
      // Decides the voxel (x, y, z) of class cls. Always inlined, as is segment_meets_cube:
      // GCC 12 left both out-of-line calls, whose entry and exit were 10 % of
      // exploration_scan's instructions (callgrind, BM_ExplorationGain/vsep: 158.1 M -> 142.2 M).
      // (The GNU spelling: a [[gnu::always_inline]] after the parameters would appertain to
      // the lambda's type, where GCC ignores it.)
      auto decide = [&](int32_t x, uint32_t cls) __attribute__((always_inline)) {
        if (check_all && !inside(x, y, z)) return;
        const VoxelKey k{x, y, z};
        const Vec3d c = grid.center_of(k);  // as the reference computes it
        const Vec3d d = c - o;
        const Vec3d q = d.x() * a + q_row;  // z_C > 0 inside the frustum
        const double inv_z = 1.0 / q.z();
        const int px = std::clamp(static_cast<int>((q.x() * inv_z + tan_h) * su), 0, w - 1);
        const int py = std::clamp(static_cast<int>((q.y() * inv_z + tan_v) * sv), 0, h - 1);
        const std::ptrdiff_t pixel = static_cast<std::ptrdiff_t>(py) * w + px;
        const double bound = depth[pixel];
        const double dist_sq = d.squaredNorm();
        VoxelKey* record = nullptr;  // where the walk stores its blocking voxel
        if (!walk_all) {
          if (dist_sq <= bound * bound) {
            ++n[cls];
            return;
          }
          // Blocked for certain by the voxel that blocked the last walk through this pixel?
          const VoxelKey& last = blocker[pixel];
          if (last.x != kNoBlocker && !(last == k) &&
              segment_meets_cube(o, c, grid.center_of(last), blocker_half))
            return;
          record = &blocker[pixel];
        }
        // The reference's own walk from o (the same cells in the same order, exact ties
        // included: viewpoints on the voxel lattice make them common), without reading the
        // voxels it enters nearer than the bound (none of them is occupied).
        bool clear;
        if constexpr (std::is_same_v<std::remove_const_t<Classes>, DenseClasses>)
          clear = line_of_sight_clear(*walk_start, c, k, inv_r, classes,
                                      walk_all ? 0.0 : bound / std::sqrt(dist_sq),
                                      kBlocksExploration, record);
        else
          clear = line_of_sight_clear(o, c, k, inv_r, classes, kBlocksExploration, record);
        if (clear) ++n[cls];
      };
      // The row's part in the dense copy, if any; every voxel outside it is unknown.
      int32_t xs = x1 + 1, xe = x1;  // dense part [xs, xe]; empty by default
      const uint8_t* row = nullptr;  // row[i]: the voxel x = row_x + i
      int32_t row_x = 0;
      if constexpr (std::is_same_v<std::remove_const_t<Classes>, DenseClasses>) {
        if (dense_cls != nullptr && static_cast<uint32_t>(y - classes.lo.y) < classes.ny &&
            static_cast<uint32_t>(z - classes.lo.z) < classes.nz) {
          xs = std::max(x0, classes.lo.x);
          xe = std::min(x1, classes.lo.x + static_cast<int32_t>(classes.nx) - 1);
          row = dense_cls + classes.index(VoxelKey{classes.lo.x, y, z});
          row_x = classes.lo.x;
        }
      }
      if (row == nullptr) {
        for (int32_t x = x0; x <= x1; ++x) {
          const uint32_t cls = classes(VoxelKey{x, y, z});
          if ((class_mask >> cls & 1u) != 0) decide(x, cls);
        }
        continue;
      }
      const bool unknown_counts = (class_mask & 1u << kUnknown) != 0;
      if (unknown_counts)
        for (int32_t x = x0; x < std::min(xs, x1 + 1); ++x)
          decide(x, kUnknown);
      // Sixteen voxels at a time, the ones of a weighted class in increasing x (the order
      // matters: a walk records its blocker for the later voxels of its pixel).
      for (int32_t x = xs; x <= xe; x += 16) {
        const uint8_t* const p = row + (x - row_x);
        uint32_t bits = row_classes(p, class_mask);
        if (xe - x < 15) bits &= (2u << (xe - x)) - 1u;
        for (; bits != 0; bits &= bits - 1u) {
          const int i = std::countr_zero(bits);
          decide(x + i, p[i] & 3u);
        }
      }
      if (unknown_counts)
        for (int32_t x = std::max(xe + 1, x0); x <= x1; ++x)
          decide(x, kUnknown);
    }
  }
  counts.unknown = n[kUnknown];
  counts.free = n[kFree];
  counts.occupied = n[kOccupied];
  return counts;
}

template ExplorationCounts GainEvaluator::Impl::exploration_scan<const DenseClasses>(
    const VoxelGrid&, const DenseClasses&, const OccupiedIndex&, const State4&, GainScratch&,
    uint32_t) const;
template ExplorationCounts GainEvaluator::Impl::exploration_scan<AccessorClasses>(
    const VoxelGrid&, AccessorClasses&, const OccupiedIndex&, const State4&, GainScratch&,
    uint32_t) const;

}  // namespace vsep
