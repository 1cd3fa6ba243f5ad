// The default depth-integration kernel for depth images: the scan's voxel set decided voxel
// by voxel over the range box around the camera; the alternative is the per-ray slab walk
// (slab_walk.cpp). This file is longer than ~600 lines on purpose: DenseScan is one class
// whose per-voxel chain (visited -> descend -> exact) must stay in one translation unit to
// stay inlined (the build has no LTO).

#include <tbb/blocked_range.h>
#include <tbb/enumerable_thread_specific.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <array>
#include <atomic>
#include <cassert>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <limits>
#include <optional>
#include <vector>

#include "rays.hpp"
#include "vsep/kernels/dda.hpp"

namespace vsep::integration {
namespace {

// ---- depth images, dense path: the scan's voxel set decided voxel by voxel ---------------
//
// The result of a scan is a set: the voxels some ray's walk visits (free) and the end
// voxels of measured rays (occupied). Near the camera hundreds of rays cross each voxel, so
// instead of walking rays this path decides membership per voxel of the local box around
// the camera (the range sphere's bounding box, a few 10^5 voxels), with the per-ray walk only
// where the decision is not robust:
//   1. Per pixel: the ray's segment (prepare(), as the per-ray path), its end voxel marked
//      occupied in a dense byte map, its reach (camera z of the end) kept in a max pyramid,
//      and its exact walk near the camera (the few voxels whose cube touches the camera;
//      which of them a walk visits depends on ties at t = 0, so they are walked exactly).
//   2. Per voxel V of the box, not occupied and not at the camera: V's projection (its cube
//      clipped to the camera's front half space) bounds the pixels whose rays meet it; the
//      pyramid prunes pixel blocks whose rays all end before V's nearest camera z. For the
//      remaining pixels a ray-box test with margin kRobust decides "the segment passes
//      through V's interior and on" (visited; a DDA in floating point visits every voxel whose
//      interior the segment crosses by far more than its rounding) or "the segment keeps
//      kRobust away from V" (not visited). Anything in between (rays along faces, ends on a
//      face) is settled by that ray's exact Amanatides-Woo walk (traverse()'s DdaWalk on the
//      segment of the per-ray path), so the set equals the per-ray DDA union exactly.
// The path applies when the camera lies inside the map extent and the box is small
// (kMaxDenseVoxels); otherwise the per-ray tile walks above are used.

constexpr double kRobust = 1e-4;  // voxel units; rounding of the tests is ~1e-6 at most
constexpr double kNearZ = 1e-6;   // camera z (voxel units) treated as "at the camera"
constexpr std::size_t kMaxDenseVoxels = std::size_t{1} << 22;

struct DenseBox {
  int32_t lo[3], hi[3];  // inclusive voxel keys
  int32_t n[3];
  [[nodiscard]] std::size_t size() const {
    return static_cast<std::size_t>(n[0]) * static_cast<std::size_t>(n[1]) *
           static_cast<std::size_t>(n[2]);
  }
  [[nodiscard]] std::size_t index(int32_t x, int32_t y, int32_t z) const {
    return (static_cast<std::size_t>(z - lo[2]) * static_cast<std::size_t>(n[1]) +
            static_cast<std::size_t>(y - lo[1])) *
               static_cast<std::size_t>(n[0]) +
           static_cast<std::size_t>(x - lo[0]);
  }
};

/// The box of voxels any ray of the scan can reach: the range sphere's bounding box (plus a
/// voxel for rounding) within the extent. Empty optional when it is too large.
std::optional<DenseBox> dense_box(const VoxelGrid& grid, const RayContext& c) {
  if (!c.origin_inside) return std::nullopt;
  const Vec3d s = c.origin * c.inv_r;
  const double reach = c.max_range * c.inv_r + 2.0;
  const VoxelKey elo = grid.extent_min_key(), ehi = grid.extent_max_key();
  const int32_t emin[3] = {elo.x, elo.y, elo.z}, emax[3] = {ehi.x, ehi.y, ehi.z};
  DenseBox b{};
  std::size_t volume = 1;
  for (int a = 0; a < 3; ++a) {
    const double lo = std::max(s[a] - reach, static_cast<double>(emin[a]));
    const double hi = std::min(s[a] + reach, static_cast<double>(emax[a]));
    b.lo[a] = static_cast<int32_t>(std::floor(lo));
    b.hi[a] = static_cast<int32_t>(std::floor(hi));
    b.n[a] = b.hi[a] - b.lo[a] + 1;
    volume *= static_cast<std::size_t>(b.n[a]);
    if (volume > kMaxDenseVoxels) return std::nullopt;
  }
  return b;
}

/// Max pyramid of the rays' reach over 2^k x 2^k lattice pixel blocks.
class ReachPyramid {
 public:
  ReachPyramid(std::vector<float> level0, int w, int h) {
    levels_.push_back({std::move(level0), w, h});
    while (w > 1 || h > 1) {
      const int w2 = (w + 1) / 2, h2 = (h + 1) / 2;
      std::vector<float> up(static_cast<std::size_t>(w2) * static_cast<std::size_t>(h2));
      const Level& lv = levels_.back();
      for (int y = 0; y < h2; ++y)
        for (int x = 0; x < w2; ++x) {
          float m = lv.at(2 * x, 2 * y);
          if (2 * x + 1 < w) m = std::max(m, lv.at(2 * x + 1, 2 * y));
          if (2 * y + 1 < h) m = std::max(m, lv.at(2 * x, 2 * y + 1));
          if (2 * x + 1 < w && 2 * y + 1 < h) m = std::max(m, lv.at(2 * x + 1, 2 * y + 1));
          up[static_cast<std::size_t>(y * w2 + x)] = m;
        }
      levels_.push_back({std::move(up), w2, h2});
      w = w2;
      h = h2;
    }
  }
  [[nodiscard]] int levels() const { return static_cast<int>(levels_.size()); }
  [[nodiscard]] float at(int level, int x, int y) const {
    return levels_[static_cast<std::size_t>(level)].at(x, y);
  }
  [[nodiscard]] float top() const { return levels_.back().at(0, 0); }

 private:
  struct Level {
    std::vector<float> v;
    int w, h;
    [[nodiscard]] float at(int x, int y) const {
      return v[static_cast<std::size_t>(y) * static_cast<std::size_t>(w) +
               static_cast<std::size_t>(x)];
    }
  };
  std::vector<Level> levels_;
};

enum class Verdict { kNo, kYes, kUnsure };

class DenseScan {
 public:
  DenseScan(const DepthScan& scan, const DenseBox& box) : scan_(scan), box_(box) {
    const Eigen::Matrix3d& R = scan.R;
    const double st = scan.stride;
    wu_ = R.col(0) * (st / scan.K.fx);
    wv_ = R.col(1) * (st / scan.K.fy);
    w0_ = R.col(2) - R.col(0) * (scan.K.cx / scan.K.fx) - R.col(1) * (scan.K.cy / scan.K.fy);
    Rt_ = R.transpose();
    box_lo_v_ = scan.ctx.box_lo * scan.ctx.inv_r;
    box_hi_v_ = scan.ctx.box_hi * scan.ctx.inv_r;
    box_lo_g_ = box_lo_v_.array() + kGuard;
    box_hi_g_ = box_hi_v_.array() - kGuard;
    // Camera-frame planes (unit normals, through the camera) outside which a cube's projected
    // pixel rectangle in visited() is empty: x/z < xl, x/z >= xr, y/z < yt, y/z >= yb.
    const PinholeIntrinsics& K = scan.K;
    const double xl = (-2.0 * st - K.cx) / K.fx, xr = ((scan.lattice_w + 1) * st - K.cx) / K.fx;
    const double yt = (-2.0 * st - K.cy) / K.fy, yb = ((scan.lattice_h + 1) * st - K.cy) / K.fy;
    side_planes_[0] = Vec3d(1.0, 0.0, -xl).normalized();
    side_planes_[1] = Vec3d(-1.0, 0.0, xr).normalized();
    side_planes_[2] = Vec3d(0.0, 1.0, -yt).normalized();
    side_planes_[3] = Vec3d(0.0, -1.0, yb).normalized();
    for (int a = 0; a < 3; ++a) {
      near_lo_[a] = static_cast<int32_t>(std::ceil(scan.s[a] - 1.0 - kRobust));
      near_hi_[a] = static_cast<int32_t>(std::floor(scan.s[a] + kRobust));
      // Shared near walks need the camera exactly on every face it is near to.
      near_axis_[a] = near_lo_[a] != near_hi_[a];
      if (near_axis_[a] && scan.s[a] != std::floor(scan.s[a])) near_exact_ = false;
    }
  }

  IntegrationResult run(VoxelGrid& grid) {
    const int lw = scan_.lattice_w, lh = scan_.lattice_h;
    occupied_.assign(box_.size(), 0);
    free_.assign(box_.size(), 0);
    std::vector<float> reach(static_cast<std::size_t>(lw) * static_cast<std::size_t>(lh), 0.0f);
    t_.assign(reach.size(), 0.0f);

    struct Local {
      RayCounts counts;
      std::array<uint8_t, 8> near{};
      uint8_t patterns = 0;
    };
    tbb::enumerable_thread_specific<Local> local;
    const int tiles_x = (lw + kTile - 1) / kTile, tiles_y = (lh + kTile - 1) / kTile;
    tbb::parallel_for(
        tbb::blocked_range<int>(0, tiles_x * tiles_y, 4), [&](const tbb::blocked_range<int>& rg) {
          Local& l = local.local();
          for (int tile = rg.begin(); tile != rg.end(); ++tile)
            gather_tile(tile % tiles_x, tile / tiles_x, reach, l.counts, l.near, l.patterns);
        });
    pyramid_.emplace(std::move(reach), lw, lh);

    IntegrationResult result;
    std::array<uint8_t, 8> near{};
    for (const Local& l : local) {
      l.counts.add_to(result);
      for (std::size_t i = 0; i < near.size(); ++i)
        near[i] |= l.near[i];
      for (int p = 0; p < 8; ++p)
        if (l.patterns >> p & 1) walk_near_pattern(p, near);
    }

    // 2. Per voxel, rows of the box in parallel (each voxel written by one task only).
    const std::size_t rows =
        static_cast<std::size_t>(box_.n[1]) * static_cast<std::size_t>(box_.n[2]);
    tbb::parallel_for(
        tbb::blocked_range<std::size_t>(0, rows, 16),
        [&](const tbb::blocked_range<std::size_t>& rg) {
          for (std::size_t r = rg.begin(); r != rg.end(); ++r) {
            const auto y =
                box_.lo[1] + static_cast<int32_t>(r % static_cast<std::size_t>(box_.n[1]));
            const auto z =
                box_.lo[2] + static_cast<int32_t>(r / static_cast<std::size_t>(box_.n[1]));
            for (int32_t x = box_.lo[0]; x <= box_.hi[0]; ++x) {
              const std::size_t i = box_.index(x, y, z);
              if (occupied_[i] || is_near(x, y, z)) continue;
              free_[i] = visited(x, y, z) ? 1 : 0;
            }
          }
        });
    for (int32_t z = near_lo_[2]; z <= near_hi_[2]; ++z)
      for (int32_t y = near_lo_[1]; y <= near_hi_[1]; ++y)
        for (int32_t x = near_lo_[0]; x <= near_hi_[0]; ++x)
          if (near[near_slot(x, y, z)] && in_box(x, y, z)) free_[box_.index(x, y, z)] = 1;
    return apply(grid, std::move(result));
  }

 private:
  /// Segment, reach and end voxel of every pixel of one 16 x 16 lattice tile, and the walks
  /// near the camera. When the camera lies exactly on the faces it touches, a walk's first
  /// voxels depend only on the signs of its direction along those axes (all crossings there
  /// tie at t = 0 and go x before y before z; the next crossing leaves the camera's voxels).
  /// So for rays that end beyond the camera's voxels only the sign pattern is recorded (bit
  /// p of `patterns`), once per tile where the corner rays agree on the signs, and the
  /// patterns are walked once per scan; other rays are walked exactly.
  void gather_tile(int tx, int ty, std::vector<float>& reach, RayCounts& counts,
                   std::array<uint8_t, 8>& near, uint8_t& patterns) {
    const int lw = scan_.lattice_w;
    const int u0 = tx * kTile, v0 = ty * kTile;
    const int u1 = std::min(u0 + kTile, lw) - 1, v1 = std::min(v0 + kTile, scan_.lattice_h) - 1;
    // The tile's sign pattern along the near axes, or -1 when its corner rays disagree (the
    // direction is linear in the pixel, so equal signs at the corners hold for the tile).
    int tile_pattern = near_exact_ ? pattern_of(w0_ + wu_ * u0 + wv_ * v0) : -1;
    for (const int iu : {u0, u1})
      for (const int iv : {v0, v1})
        if (tile_pattern >= 0 && pattern_of(w0_ + wu_ * iu + wv_ * iv) != tile_pattern)
          tile_pattern = -1;
    for (int iv = v0; iv <= v1; ++iv) {
      const float* depth_row = scan_.depth.ptr<float>(iv * scan_.stride);
      const Vec3d w_row = w0_ + wv_ * iv;
      for (int iu = u0; iu <= u1; ++iu) {
        const std::size_t j = static_cast<std::size_t>(iv) * static_cast<std::size_t>(lw) +
                              static_cast<std::size_t>(iu);
        float t = 0.0f;
        uint8_t end_mark = 0;
        bool have_seg = false;
        Segment seg;
        const FastRay r = fast_ray(depth_row[iu * scan_.stride], w_row + wu_ * iu, counts);
        if (r.status == FastRay::kNone) continue;
        if (r.status == FastRay::kDone) {
          t = r.t;
          end_mark = r.end_mark;
          if (end_mark == kMarkOccupied)
            std::atomic_ref<uint8_t>(occupied_[box_.index(r.end[0], r.end[1], r.end[2])])
                .store(1, std::memory_order_relaxed);
        } else {
          if (!segment(iu, iv, counts, seg)) continue;
          have_seg = true;
          t = std::max(static_cast<float>(scan_.R.col(2).dot(seg.b - scan_.s)), 1e-30f);
          end_mark = seg.end_mark;
          if (end_mark == kMarkOccupied)
            std::atomic_ref<uint8_t>(occupied_[end_index(seg)]).store(1, std::memory_order_relaxed);
        }
        reach[j] = t;
        t_[j] = end_mark == 0 ? -t : t;  // negative: the end voxel is not visited
        // |b - s| >= camera z: rays reaching z >= 2 end outside the camera's voxels.
        if (near_exact_ && t >= 2.0f) {
          const int p = tile_pattern >= 0 ? tile_pattern : pattern_of(w0_ + wu_ * iu + wv_ * iv);
          if (p >= 0) {
            patterns = static_cast<uint8_t>(patterns | (1u << p));
            continue;
          }
        }
        if (!have_seg) {
          RayCounts ignored;
          if (!segment(iu, iv, ignored, seg)) continue;
        }
        walk_near(seg, near);
      }
    }
  }

  /// Direction of lattice pixel (iu, iv), unit camera z (written out: Eigen's expression
  /// templates are not always inlined here).
  [[nodiscard]] Vec3d direction(int iu, int iv) const {
    const double u = iu, v = iv;
    return {w0_.x() + wu_.x() * u + wv_.x() * v, w0_.y() + wu_.y() * u + wv_.y() * v,
            w0_.z() + wu_.z() * u + wv_.z() * v};
  }

  /// Sign pattern of direction w along the near axes (bit a: negative), or -1 when some
  /// component is too small for its sign to be robust.
  [[nodiscard]] int pattern_of(const Vec3d& w) const {
    int p = 0;
    for (int a = 0; a < 3; ++a) {
      if (!near_axis_[a]) continue;
      if (std::abs(w[a]) < 1e-6) return -1;
      if (w[a] < 0.0) p |= 1 << a;
    }
    return p;
  }

  /// The voxels at the camera that walks with direction sign pattern p (bit a: negative
  /// along axis a) visit when the camera lies exactly on those faces: see gather_row.
  void walk_near_pattern(int pattern, std::array<uint8_t, 8>& near) const {
    int32_t k[3] = {floor_to_int(scan_.s.x()), floor_to_int(scan_.s.y()),
                    floor_to_int(scan_.s.z())};
    near[near_slot(k[0], k[1], k[2])] = 1;
    for (int a = 0; a < 3; ++a)
      if (near_lo_[a] != near_hi_[a] && (pattern >> a & 1)) {
        --k[a];
        near[near_slot(k[0], k[1], k[2])] = 1;
      }
  }

  static constexpr double kGuard =
      1e-9;  // voxel units (relative for the range); rounding differs by ~1e-13

  struct FastRay {
    enum Status { kNone, kDone, kExact } status = kExact;
    float t = 0.0f;  // camera z of the end, voxel units
    uint8_t end_mark = 0;
    int32_t end[3] = {0, 0, 0};
  };

  /// What prepare() decides for a pixel of depth `depth` along its linear direction w
  /// instead of the exact unprojection, where that cannot change the outcome: every decision
  /// (range cut, inside the extent, the end voxel) is taken only with a guard band far above
  /// the difference in rounding (~1e-10 voxel); otherwise kExact asks for prepare() itself.
  [[nodiscard]] FastRay fast_ray(float depth, const Vec3d& w, RayCounts& counts) const {
    FastRay r;
    const double z = depth;
    if (!(z > 0.0 && z <= std::numeric_limits<float>::max())) {  // NaN, <= 0, inf
      ++counts.skipped;
      r.status = FastRay::kNone;
      return r;
    }
    const double len2 = w.squaredNorm() * z * z;
    const RayContext& c = scan_.ctx;
    if (c.min_range > 0.0 && len2 < c.min_range * c.min_range * (1.0 + kGuard)) return r;
    const double max2 = c.max_range * c.max_range;
    if (len2 > max2 * (1.0 - kGuard) && len2 < max2 * (1.0 + kGuard)) return r;
    const bool cut = len2 > max2;
    const double tz = (cut ? z * (c.max_range / std::sqrt(len2)) : z) * c.inv_r;
    const Vec3d b = scan_.s + w * tz;
    for (int a = 0; a < 3; ++a) {
      if (!(b[a] > box_lo_g_[a] && b[a] < box_hi_g_[a])) return r;
      const int32_t k = floor_to_int(b[a]);
      if (!(std::abs(b[a] - k - 0.5) < 0.5 - kGuard)) return r;  // not within kGuard of a face
      r.end[a] = k;
    }
    ++counts.rays;
    if (cut) ++counts.clipped_range;
    r.status = FastRay::kDone;
    r.t = std::max(static_cast<float>(tz), 1e-30f);
    r.end_mark = cut ? uint8_t{0} : kMarkOccupied;
    return r;
  }

  /// The segment of lattice pixel (iu, iv) exactly as the per-ray path computes it.
  bool segment(int iu, int iv, RayCounts& counts, Segment& seg) const {
    const int u = iu * scan_.stride, v = iv * scan_.stride;
    const double z = scan_.depth.ptr<float>(v)[u];
    if (!std::isfinite(z) || z <= 0.0) {
      ++counts.skipped;
      return false;
    }
    const Vec3d p_C = scan_.K.unproject(u, v) * z;
    return prepare(scan_.ctx, scan_.ctx.origin + scan_.R * p_C, counts, seg);
  }

  [[nodiscard]] std::size_t end_index(const Segment& seg) const {
    const int32_t x = floor_to_int(seg.b.x()), y = floor_to_int(seg.b.y()),
                  z = floor_to_int(seg.b.z());
    assert(in_box(x, y, z));
    return box_.index(x, y, z);
  }
  [[nodiscard]] bool in_box(int32_t x, int32_t y, int32_t z) const {
    return x >= box_.lo[0] && x <= box_.hi[0] && y >= box_.lo[1] && y <= box_.hi[1] &&
           z >= box_.lo[2] && z <= box_.hi[2];
  }
  [[nodiscard]] bool is_near(int32_t x, int32_t y, int32_t z) const {
    return x >= near_lo_[0] && x <= near_hi_[0] && y >= near_lo_[1] && y <= near_hi_[1] &&
           z >= near_lo_[2] && z <= near_hi_[2];
  }
  [[nodiscard]] std::size_t near_slot(int32_t x, int32_t y, int32_t z) const {
    return static_cast<std::size_t>((x - near_lo_[0]) | ((y - near_lo_[1]) << 1) |
                                    ((z - near_lo_[2]) << 2));
  }

  /// Exact walk of the segment while it is in the voxels at the camera (keys only move away
  /// from the start on each axis, so once outside that key box it never returns).
  void walk_near(const Segment& seg, std::array<uint8_t, 8>& near) const {
    detail::DdaWalk w(seg.a, seg.b, 1.0);
    for (;;) {
      if (!is_near(w.key[0], w.key[1], w.key[2])) return;
      if (w.remaining > 0 || seg.end_mark != 0) near[near_slot(w.key[0], w.key[1], w.key[2])] = 1;
      if (w.remaining == 0) return;
      (void)w.advance();
    }
  }

  /// Does the exact walk of pixel (iu, iv) visit voxel k other than as an excluded end?
  bool exact(int iu, int iv, const int32_t k[3]) const {
    RayCounts ignored;
    Segment seg;
    if (!segment(iu, iv, ignored, seg)) return false;
    detail::DdaWalk w(seg.a, seg.b, 1.0);
    for (;;) {
      bool past = false, here = true;
      for (int a = 0; a < 3; ++a) {
        const int32_t diff = w.key[a] - k[a];
        if (diff != 0) here = false;
        if (w.step[a] == 0 ? diff != 0 : diff * w.step[a] > 0) past = true;
      }
      if (past) return false;
      if (here) return w.remaining > 0 || seg.end_mark != 0;
      if (w.remaining == 0) return false;
      (void)w.advance();
    }
  }

  /// Robust test of pixel (iu, iv) against the voxel with low corner c (relative to the
  /// camera, voxel units): the segment is [0, |t|] along the pixel's direction w.
  [[nodiscard]] Verdict test(int iu, int iv, const Vec3d& c) const {
    const float tf = t_[static_cast<std::size_t>(iv) * static_cast<std::size_t>(scan_.lattice_w) +
                        static_cast<std::size_t>(iu)];
    if (tf == 0.0f) return Verdict::kNo;  // no ray
    const double t = std::abs(static_cast<double>(tf));
    const Vec3d w = direction(iu, iv);
    double in_lo = 0.0, in_hi = t, out_lo = 0.0, out_hi = t;
    for (int a = 0; a < 3; ++a) {
      const double lo = c[a], hi = c[a] + 1.0;
      if (w[a] == 0.0) {
        if (lo - kRobust > 0.0 || hi + kRobust < 0.0) return Verdict::kNo;
        if (!(lo + kRobust < 0.0 && hi - kRobust > 0.0)) in_hi = -1.0;
        continue;
      }
      // The slab [lo, hi] of axis a in ray parameter (camera z), widened and narrowed by
      // kRobust: the outer and inner cubes.
      const double inv = 1.0 / w[a];
      const double l0 = lo * inv, l1 = l0 + inv, m = kRobust * std::abs(inv);
      const double enter = std::min(l0, l1), leave = std::max(l0, l1);
      in_lo = std::max(in_lo, enter + m);
      in_hi = std::min(in_hi, leave - m);
      out_lo = std::max(out_lo, enter - m);
      out_hi = std::min(out_hi, leave + m);
    }
    if (out_lo > out_hi) return Verdict::kNo;
    if (!(in_lo < in_hi)) return Verdict::kUnsure;
    if (tf > 0.0f) return Verdict::kYes;
    // The end voxel does not count: the end must lie robustly outside V.
    const Vec3d e = w * t;
    bool outside = false, inside = true;
    for (int a = 0; a < 3; ++a) {
      if (e[a] < c[a] - kRobust || e[a] > c[a] + 1.0 + kRobust) outside = true;
      if (!(e[a] > c[a] + kRobust && e[a] < c[a] + 1.0 - kRobust)) inside = false;
    }
    return outside ? Verdict::kYes : (inside ? Verdict::kNo : Verdict::kUnsure);
  }

  [[nodiscard]] bool pixel(int iu, int iv, const Vec3d& c, const int32_t k[3]) const {
    const Verdict v = test(iu, iv, c);
    return v == Verdict::kYes || (v == Verdict::kUnsure && exact(iu, iv, k));
  }

  struct Query {
    Vec3d c;             // low corner relative to the camera
    int32_t k[3];        // the voxel
    double z_min;        // nearest camera z of the voxel
    int u0, u1, v0, v1;  // lattice pixel rectangle
    // The projected cube's outline as half planes a u + b v + c <= 0 (unit normals, lattice
    // pixels, outward); empty when not used (cube at the camera plane).
    int edges = 0;
    double ea[8], eb[8], ec[8];
    /// Some edge has the whole rectangle more than kOutlineMargin outside.
    [[nodiscard]] bool outside(int x0, int x1, int y0, int y1) const {
      for (int e = 0; e < edges; ++e)
        if (ea[e] * (ea[e] > 0.0 ? x0 : x1) + eb[e] * (eb[e] > 0.0 ? y0 : y1) + ec[e] >
            kOutlineMargin)
          return true;
      return false;
    }
  };

  /// Margin of the outline test in lattice pixels: a pixel this far outside the projected
  /// cube has a ray missing the cube by far more than kRobust (for z_min >= kOutlineMinZ),
  /// which the ray-box test would also find.
  static constexpr double kOutlineMargin = 1.0;
  static constexpr double kOutlineMinZ = 0.5;

  /// Convex hull (counter-clockwise in (u, v)) of the projected corners, as half planes.
  static void outline(Query& q, std::array<std::array<double, 2>, 8> pts) {
    std::sort(pts.begin(), pts.end());
    std::array<std::array<double, 2>, 16> hull;
    int n = 0;
    const auto cross = [](const std::array<double, 2>& o, const std::array<double, 2>& a,
                          const std::array<double, 2>& b) {
      return (a[0] - o[0]) * (b[1] - o[1]) - (a[1] - o[1]) * (b[0] - o[0]);
    };
    for (int i = 0; i < 8; ++i) {
      while (n >= 2 && cross(hull[n - 2], hull[n - 1], pts[i]) <= 0.0)
        --n;
      hull[n++] = pts[i];
    }
    for (int i = 6, lower = n + 1; i >= 0; --i) {
      while (n >= lower && cross(hull[n - 2], hull[n - 1], pts[i]) <= 0.0)
        --n;
      hull[n++] = pts[i];
    }
    --n;  // the last point repeats the first
    q.edges = 0;
    if (n < 3 || n > 8) return;
    for (int i = 0; i < n; ++i) {
      const auto& a = hull[i];
      const auto& b = hull[(i + 1) % n];
      const double dx = b[0] - a[0], dy = b[1] - a[1];
      const double len = std::sqrt(dx * dx + dy * dy);
      if (!(len > 0.0)) return;
      // Counter-clockwise in (u, v): the outward normal is (dy, -dx).
      q.ea[i] = dy / len;
      q.eb[i] = -dx / len;
      q.ec[i] = -(q.ea[i] * a[0] + q.eb[i] * a[1]);
    }
    q.edges = n;
  }

  /// A lower bound on the ray parameter (camera z) at which any ray of the pixel rectangle
  /// enters the cube widened by kRobust: per axis whose direction keeps its sign over the
  /// rectangle, the entry face's parameter c / w_a is linear-fractional in the pixel, so its
  /// minimum is at a corner; the entry is the largest of these. Rays ending before it miss V.
  [[nodiscard]] double entry_bound(const Query& q, int x0, int x1, int y0, int y1) const {
    double bound = 0.0;
    const Vec3d w[4] = {direction(x0, y0), direction(x1, y0), direction(x0, y1), direction(x1, y1)};
    for (int a = 0; a < 3; ++a) {
      const bool up = w[0][a] > 0.0;
      double lo = std::numeric_limits<double>::infinity();
      bool ok = true;
      for (const Vec3d& d : w) {
        if (!(up ? d[a] > 1e-12 : d[a] < -1e-12)) {
          ok = false;
          break;
        }
        const double face = up ? q.c[a] - kRobust : q.c[a] + 1.0 + kRobust;
        lo = std::min(lo, face / d[a]);
      }
      if (ok) bound = std::max(bound, lo);
    }
    return bound;
  }

  bool descend(const Query& q, int level, int bx, int by) const {
    if (static_cast<double>(pyramid_->at(level, bx, by)) < q.z_min - kRobust) return false;
    const int x0 = std::max(bx << level, q.u0), x1 = std::min(((bx + 1) << level) - 1, q.u1);
    const int y0 = std::max(by << level, q.v0), y1 = std::min(((by + 1) << level) - 1, q.v1);
    if (x0 > x1 || y0 > y1) return false;
    if (q.outside(x0, x1, y0, y1)) return false;
    if (level >= 2 &&
        static_cast<double>(pyramid_->at(level, bx, by)) < entry_bound(q, x0, x1, y0, y1))
      return false;
    if (level <= 2) {
      const float z_min = static_cast<float>(q.z_min - kRobust);
      const int lw = scan_.lattice_w;
      for (int y = y0; y <= y1; ++y)
        for (int x = x0; x <= x1; ++x) {
          const float t = t_[static_cast<std::size_t>(y) * static_cast<std::size_t>(lw) +
                             static_cast<std::size_t>(x)];
          if (std::abs(t) < z_min || q.outside(x, x, y, y)) continue;
          if (pixel(x, y, q.c, q.k)) return true;
        }
      return false;
    }
    for (int cy = 0; cy < 2; ++cy)
      for (int cx = 0; cx < 2; ++cx) {
        const int nx = 2 * bx + cx, ny = 2 * by + cy;
        if ((nx << (level - 1)) > q.u1 || (ny << (level - 1)) > q.v1) continue;
        if (descend(q, level - 1, nx, ny)) return true;
      }
    return false;
  }

  /// Is voxel (x, y, z), not at the camera, visited by some ray's walk (not as an excluded end)?
  bool visited(int32_t x, int32_t y, int32_t z) const {
    Query q;
    q.k[0] = x;
    q.k[1] = y;
    q.k[2] = z;
    q.c = Vec3d(x - scan_.s.x(), y - scan_.s.y(), z - scan_.s.z());
    const Vec3d p0 = Rt_ * q.c;
    // Cheap rejection by the cube's bounding sphere: behind the camera, beyond every ray, or
    // outside one of the four planes beyond which the pixel rectangle below comes out empty.
    {
      constexpr double kHalfDiagonal = 0.8660254037844387;  // sqrt(3) / 2, rounded up below
      const Vec3d pc = p0 + 0.5 * (Rt_.col(0) + Rt_.col(1) + Rt_.col(2));
      const double r = kHalfDiagonal * (1.0 + 1e-9) + kRobust;
      if (pc.z() + r <= kNearZ) return false;
      if (static_cast<double>(pyramid_->top()) < pc.z() - r - kRobust) return false;
      for (const Vec3d& n : side_planes_)
        if (n.dot(pc) < -r) return false;
    }
    Vec3d p[8];
    double z_min = std::numeric_limits<double>::infinity(), z_max = -z_min;
    for (int i = 0; i < 8; ++i) {
      p[i] = p0;
      if (i & 1) p[i] += Rt_.col(0);
      if (i & 2) p[i] += Rt_.col(1);
      if (i & 4) p[i] += Rt_.col(2);
      z_min = std::min(z_min, p[i].z());
      z_max = std::max(z_max, p[i].z());
    }
    if (z_max <= kNearZ) return false;  // behind the camera
    if (static_cast<double>(pyramid_->top()) < z_min - kRobust) return false;
    q.z_min = z_min;
    // Bounding rectangle of the projection of the cube clipped to z >= kNearZ.
    double xmin = std::numeric_limits<double>::infinity(), xmax = -xmin, ymin = xmin, ymax = -xmin;
    auto add = [&](double px, double py, double pz) {
      xmin = std::min(xmin, px / pz);
      xmax = std::max(xmax, px / pz);
      ymin = std::min(ymin, py / pz);
      ymax = std::max(ymax, py / pz);
    };
    bool clipped = false;
    for (int i = 0; i < 8; ++i) {
      if (p[i].z() >= kNearZ)
        add(p[i].x(), p[i].y(), p[i].z());
      else
        clipped = true;
      for (int bit = 1; bit < 8; bit <<= 1) {
        if (i & bit) continue;
        const Vec3d& a = p[i];
        const Vec3d& b = p[i | bit];
        if ((a.z() < kNearZ) != (b.z() < kNearZ)) {
          const double f = (kNearZ - a.z()) / (b.z() - a.z());
          add(a.x() + f * (b.x() - a.x()), a.y() + f * (b.y() - a.y()), kNearZ);
        }
      }
    }
    const PinholeIntrinsics& K = scan_.K;
    const double st = scan_.stride;
    const auto lattice = [&](double v, double f, double c0, int n, bool up) {
      const double l = (f * v + c0) / st;
      const double r = up ? std::ceil(l) + 1.0 : std::floor(l) - 1.0;
      return static_cast<int>(std::clamp(r, -1.0, static_cast<double>(n)));
    };
    q.u0 = std::max(0, lattice(xmin, K.fx, K.cx, scan_.lattice_w, false));
    q.u1 = std::min(scan_.lattice_w - 1, lattice(xmax, K.fx, K.cx, scan_.lattice_w, true));
    q.v0 = std::max(0, lattice(ymin, K.fy, K.cy, scan_.lattice_h, false));
    q.v1 = std::min(scan_.lattice_h - 1, lattice(ymax, K.fy, K.cy, scan_.lattice_h, true));
    if (q.u0 > q.u1 || q.v0 > q.v1) return false;
    q.edges = 0;
    // The pixel at the projected centre first: inside the free volume it settles the voxel.
    const Vec3d pc = p0 + 0.5 * (Rt_.col(0) + Rt_.col(1) + Rt_.col(2));
    if (pc.z() > kNearZ) {
      const double uc = (K.fx * pc.x() / pc.z() + K.cx) / st,
                   vc = (K.fy * pc.y() / pc.z() + K.cy) / st;
      if (uc > -0.5 && vc > -0.5 && uc < scan_.lattice_w - 0.5 && vc < scan_.lattice_h - 0.5 &&
          test(static_cast<int>(uc + 0.5), static_cast<int>(vc + 0.5), q.c) == Verdict::kYes)
        return true;
    }
    if (!clipped && z_min >= kOutlineMinZ) {
      std::array<std::array<double, 2>, 8> pts;
      for (int i = 0; i < 8; ++i)
        pts[static_cast<std::size_t>(i)] = {(K.fx * p[i].x() / p[i].z() + K.cx) / st,
                                            (K.fy * p[i].y() / p[i].z() + K.cy) / st};
      outline(q, pts);
    }
    int level = 0;
    while (level + 1 < pyramid_->levels() &&
           ((q.u1 >> level) - (q.u0 >> level) > 1 || (q.v1 >> level) - (q.v0 >> level) > 1))
      ++level;
    for (int by = q.v0 >> level; by <= (q.v1 >> level); ++by)
      for (int bx = q.u0 >> level; bx <= (q.u1 >> level); ++bx)
        if (descend(q, level, bx, by)) return true;
    return false;
  }

  /// Applies the marks block by block in key order (z, y, x), like the per-ray path.
  IntegrationResult apply(VoxelGrid& grid, IntegrationResult result) {
    const int32_t blo[3] = {box_.lo[0] >> kBlockShift, box_.lo[1] >> kBlockShift,
                            box_.lo[2] >> kBlockShift};
    const int32_t bhi[3] = {box_.hi[0] >> kBlockShift, box_.hi[1] >> kBlockShift,
                            box_.hi[2] >> kBlockShift};
    std::vector<BlockKey> marked;
    for (int32_t bz = blo[2]; bz <= bhi[2]; ++bz)
      for (int32_t by = blo[1]; by <= bhi[1]; ++by)
        for (int32_t bx = blo[0]; bx <= bhi[0]; ++bx) {
          const BlockKey b{bx, by, bz};
          if (any_marked(b)) marked.push_back(b);
        }
    std::size_t new_blocks = 0;
    for (const BlockKey& b : marked)
      new_blocks += grid.find_block(b) == nullptr ? 1 : 0;
    if (grid.would_exceed_memory(new_blocks))
      return reject(IntegrationStatus::kMemoryCapExceeded,
                    "scan needs " + std::to_string(new_blocks) +
                        " new blocks, which would exceed max_memory_bytes = " +
                        std::to_string(grid.config().max_memory_bytes));
    const std::size_t blocks_before = grid.num_blocks();
    for (const BlockKey& b : marked) {
      const uint32_t index = grid.get_or_allocate(b);
      bool changed = false;
      for (int i = 0; i < kBlockVoxels; ++i) {
        const VoxelKey k = voxel_of(b, i);
        if (!in_box(k.x, k.y, k.z)) continue;
        const std::size_t j = box_.index(k.x, k.y, k.z);
        if (!occupied_[j] && !free_[j]) continue;
        const bool hit = occupied_[j] != 0;
        changed |= grid.update_occupancy(index, i, hit);
        ++(hit ? result.voxels_hit : result.voxels_miss);
      }
      if (changed) result.blocks_changed.push_back(index);
    }
    result.blocks_allocated = grid.num_blocks() - blocks_before;
    std::sort(result.blocks_changed.begin(), result.blocks_changed.end());
    return result;
  }

  [[nodiscard]] bool any_marked(const BlockKey& b) const {
    const int32_t x0 = std::max(b.x << kBlockShift, box_.lo[0]),
                  x1 = std::min((b.x << kBlockShift) + kBlockMask, box_.hi[0]);
    const int32_t y0 = std::max(b.y << kBlockShift, box_.lo[1]),
                  y1 = std::min((b.y << kBlockShift) + kBlockMask, box_.hi[1]);
    const int32_t z0 = std::max(b.z << kBlockShift, box_.lo[2]),
                  z1 = std::min((b.z << kBlockShift) + kBlockMask, box_.hi[2]);
    for (int32_t z = z0; z <= z1; ++z)
      for (int32_t y = y0; y <= y1; ++y)
        for (int32_t x = x0; x <= x1; ++x) {
          const std::size_t j = box_.index(x, y, z);
          if (occupied_[j] | free_[j]) return true;
        }
    return false;
  }

  const DepthScan& scan_;
  DenseBox box_;
  Vec3d w0_, wu_, wv_;                // ray direction of lattice pixel (iu, iv): w0 + iu wu + iv wv
  Eigen::Matrix3d Rt_;                // world -> camera rotation
  Vec3d box_lo_v_, box_hi_v_;         // the clip box of prepare(), voxel units
  Vec3d box_lo_g_, box_hi_g_;         // ... shrunk by kGuard
  std::array<Vec3d, 4> side_planes_;  // camera frame: inside when n . p >= 0
  int32_t near_lo_[3], near_hi_[3];   // keys of the voxels whose cube touches the camera
  bool near_axis_[3];                 // two voxels along this axis touch the camera
  bool near_exact_ = true;            // the camera lies exactly on the faces it touches
  std::vector<uint8_t> occupied_, free_;
  std::vector<float> t_;  // per lattice pixel: camera z of the end, negative: end excluded
  std::optional<ReachPyramid> pyramid_;
};

}  // namespace

std::optional<IntegrationResult> integrate_dense(VoxelGrid& grid, const DepthScan& scan) {
  if (const std::optional<DenseBox> box = dense_box(grid, scan.ctx))
    return DenseScan(scan, *box).run(grid);
  return std::nullopt;
}

}  // namespace vsep::integration
