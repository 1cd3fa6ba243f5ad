// Alternative depth-integration kernel, kept for what the dense scan does not cover (point
// clouds, cameras outside the map extent, range boxes larger than its cap); the default for
// depth images is the dense scan (dense_scan.cpp). Per-ray slab walks (per unit slab of the
// dominant axis), the rays of a 16 x 16 pixel tile sharing their walk near the camera, and the
// marks merged and applied in sorted block-key order.

#include <tbb/blocked_range.h>
#include <tbb/enumerable_thread_specific.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <array>
#include <cstddef>
#include <cstdint>
#include <deque>
#include <limits>
#include <string>
#include <vector>

#include "rays.hpp"

namespace vsep::integration {
namespace {

/// Voxel marks of one scan, in sparse 8^3 blocks (one byte per voxel). Blocks live in a
/// deque so that the pointer a ray walk holds stays valid while new blocks are added.
class MarkSet : public RayCounts {
 public:
  using Marks = std::array<uint8_t, kBlockVoxels>;

  [[nodiscard]] uint8_t* block(const BlockKey& b) {
    const auto [it, inserted] = index_.try_emplace(b, static_cast<uint32_t>(keys_.size()));
    if (inserted) {
      keys_.push_back(b);
      marks_.emplace_back().fill(0);
    }
    return marks_[it->second].data();
  }

  void merge_into(MarkSet& out) const {
    for (std::size_t j = 0; j < keys_.size(); ++j) {
      uint8_t* dst = out.block(keys_[j]);
      for (std::size_t i = 0; i < kBlockVoxels; ++i)
        dst[i] |= marks_[j][i];
    }
  }

  [[nodiscard]] std::size_t size() const { return keys_.size(); }
  [[nodiscard]] const BlockKey& key(std::size_t j) const { return keys_[j]; }
  [[nodiscard]] const Marks& marks(std::size_t j) const { return marks_[j]; }

 private:
  tsl::robin_map<BlockKey, uint32_t, KeyHash> index_;
  std::vector<BlockKey> keys_;
  std::deque<Marks> marks_;
};

/// Marks voxels into a MarkSet, caching the block it wrote last.
class Marker {
 public:
  explicit Marker(MarkSet& marks) : marks_(marks) {}
  void mark(const int32_t key[3], uint8_t bits) {
    uint8_t* blk =
        block(BlockKey{key[0] >> kBlockShift, key[1] >> kBlockShift, key[2] >> kBlockShift});
    blk[(key[0] & kBlockMask) | ((key[1] & kBlockMask) << kBlockShift) |
        ((key[2] & kBlockMask) << (2 * kBlockShift))] |= bits;
  }
  [[nodiscard]] MarkSet& marks() { return marks_; }
  /// The marks of block b, through a small direct-mapped cache: the walks of one tile go
  /// back and forth between the blocks near the camera and those at the rays' ends.
  [[nodiscard]] uint8_t* block(const BlockKey& b) {
    const auto slot = static_cast<std::size_t>((b.x & 3) | ((b.y & 3) << 2) | ((b.z & 1) << 4));
    Entry& e = cache_[slot];
    if (e.blk == nullptr || !(e.key == b)) {
      e.key = b;
      e.blk = marks_.block(b);
    }
    return e.blk;
  }

 private:
  struct Entry {
    BlockKey key{};
    uint8_t* blk = nullptr;
  };
  MarkSet& marks_;
  std::array<Entry, 32> cache_{};
};

/// A walk's position in the mark blocks (block pointer, local coordinates): a step of one
/// voxel looks a block up only when it leaves the current one.
class Cursor {
 public:
  Cursor(Marker& mk, const int32_t key[3]) : mk_(mk) {
    for (int a = 0; a < 3; ++a) {
      local_[a] = key[a] & kBlockMask;
      block_[a] = key[a] >> kBlockShift;
    }
    blk_ = mk_.block(BlockKey{block_[0], block_[1], block_[2]});
    index();
  }
  /// Moves by delta in {-1, 0, 1} along axis a.
  void step(int a, int32_t delta) {
    local_[a] += delta;
    if (static_cast<unsigned>(local_[a]) > static_cast<unsigned>(kBlockMask)) {
      local_[a] &= kBlockMask;
      block_[a] += delta;
      blk_ = mk_.block(BlockKey{block_[0], block_[1], block_[2]});
    }
    index();
  }
  void mark(uint8_t bits) { blk_[li_] |= bits; }

 private:
  void index() { li_ = local_[0] | (local_[1] << kBlockShift) | (local_[2] << (2 * kBlockShift)); }
  Marker& mk_;
  int32_t local_[3];
  int32_t block_[3];
  uint8_t* blk_;
  int32_t li_ = 0;
};

/// Cell of coordinate v = p(X) on a slab's exit face X, p moving with sign `along` as the
/// walk advances. When v is exactly on a cell face the p crossing ties with the m crossing;
/// like traverse() the lower axis goes first, so the slab keeps the cell before the crossing
/// when m < p (`m_first`) and the one after it otherwise.
/// The result never moves against the walk from the entry cell `k_in` (and at most one cell
/// along it): a ray that starts exactly on a face crosses nothing there.
inline int32_t cell_on_exit_face(double v, double along, bool m_first, int32_t k_in) {
  int32_t k = floor_to_int(v);
  if (v == static_cast<double>(k) && ((along > 0.0 && m_first) || (along < 0.0 && !m_first))) --k;
  if (along > 0.0) return std::clamp(k, k_in, k_in + 1);
  if (along < 0.0) return std::clamp(k, k_in - 1, k_in);
  return k_in;
}

/// The walking axis m of a slab walk and the two others, p < q (so ties go to p first).
struct Axes {
  int m, p, q;
};

inline Axes axes_for(int m) {
  return m == 0 ? Axes{0, 1, 2} : (m == 1 ? Axes{1, 0, 2} : Axes{2, 0, 1});
}

inline int dominant_axis(const Vec3d& d) {
  const Vec3d a = d.cwiseAbs();
  return a.x() >= a.y() ? (a.x() >= a.z() ? 0 : 2) : (a.y() >= a.z() ? 1 : 2);
}

/// Slab walk of the segment a -> b (voxel units) along axis m, for |d_p|, |d_q| <= |d_m|:
/// inside each unit slab of m the segment changes its p and q cells at most once each, so
/// the voxels of a slab follow from p and q on its two faces (Amanatides-Woo's voxel set,
/// computed per slab instead of per face crossing: fewer, more predictable branches).
/// Starts at slab i, entered in cell (kp, kq); every voxel is marked free except the end
/// voxel floor(b), which gets end_mark. slope_p = d_p / d_m, slope_q = d_q / d_m.
void walk_slabs(const Axes& ax, const Vec3d& a, const Vec3d& b, double slope_p, double slope_q,
                int32_t i, int32_t kp, int32_t kq, uint8_t end_mark, Marker& mk) {
  const int m = ax.m, p = ax.p, q = ax.q;
  const int32_t sigma = b[m] >= a[m] ? 1 : -1;
  const int32_t i_end = floor_to_int(b[m]);
  const double along_p = slope_p * sigma, along_q = slope_q * sigma;
  const bool mp = m < p, mq = m < q;
  // Where p or q crosses a face, relative to a[m]: (face - a) / slope, as a multiply.
  const double inv_p = slope_p != 0.0 ? 1.0 / slope_p : 0.0,
               inv_q = slope_q != 0.0 ? 1.0 / slope_q : 0.0;
  int32_t key[3];
  if (i != i_end) {
    // Slabs before the last, branch-free: the entry cell, the cell between the p and q
    // crossings (a duplicate unless both change) and the exit cell, all free.
    key[m] = i;
    key[p] = kp;
    key[q] = kq;
    Cursor cur(mk, key);
    for (; i != i_end; i += sigma) {
      const double X = sigma > 0 ? i + 1.0 : static_cast<double>(i);  // the slab's exit face
      const int32_t kp_out = cell_on_exit_face(a[p] + (X - a[m]) * slope_p, along_p, mp, kp);
      const int32_t kq_out = cell_on_exit_face(a[q] + (X - a[m]) * slope_q, along_q, mq, kq);
      const double xp = (std::max(kp, kp_out) - a[p]) * inv_p,
                   xq = (std::max(kq, kq_out) - a[q]) * inv_q;
      const bool dp = kp_out != kp, dq = kq_out != kq;
      const bool p_first = dp & (!dq | (sigma * xp <= sigma * xq));  // ties: p (the lower axis)
      cur.mark(kMarkFree);
      cur.step(p_first ? p : q, p_first ? kp_out - kp : kq_out - kq);
      cur.mark(kMarkFree);
      cur.step(p_first ? q : p, p_first ? kq_out - kq : kp_out - kp);
      cur.mark(kMarkFree);
      cur.step(m, sigma);
      kp = kp_out;
      kq = kq_out;
    }
  }
  // The last slab ends in the end voxel floor(b), which gets end_mark instead of free.
  const int32_t kp_out = floor_to_int(b[p]), kq_out = floor_to_int(b[q]);
  const bool dp = kp_out != kp, dq = kq_out != kq;
  key[m] = i;
  key[p] = kp;
  key[q] = kq;
  if (dp || dq) mk.mark(key, kMarkFree);
  if (dp && dq) {
    const double xp = (std::max(kp, kp_out) - a[p]) * inv_p,
                 xq = (std::max(kq, kq_out) - a[q]) * inv_q;
    if (sigma * xp <= sigma * xq)
      key[p] = kp_out;
    else
      key[q] = kq_out;
    mk.mark(key, kMarkFree);
  }
  key[p] = kp_out;
  key[q] = kq_out;
  if (end_mark != 0) mk.mark(key, end_mark);
}

/// The whole segment a -> b along its own dominant axis.
void walk_segment(const Vec3d& a, const Vec3d& b, uint8_t end_mark, Marker& mk) {
  const Vec3d d = b - a;
  const Axes ax = axes_for(dominant_axis(d));
  const double dm = d[ax.m];
  const double slope_p = dm == 0.0 ? 0.0 : d[ax.p] / dm, slope_q = dm == 0.0 ? 0.0 : d[ax.q] / dm;
  walk_slabs(ax, a, b, slope_p, slope_q, floor_to_int(a[ax.m]), floor_to_int(a[ax.p]),
             floor_to_int(a[ax.q]), end_mark, mk);
}

void trace(const RayContext& c, const Vec3d& endpoint, Marker& mk) {
  Segment seg;
  if (prepare(c, endpoint, mk.marks(), seg)) walk_segment(seg.a, seg.b, seg.end_mark, mk);
}

template <class TraceRows>
IntegrationResult integrate(VoxelGrid& grid, std::size_t rows, TraceRows&& trace_rows) {
  tbb::enumerable_thread_specific<MarkSet> local;
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, rows, 8),
                    [&](const tbb::blocked_range<std::size_t>& range) {
                      trace_rows(range.begin(), range.end(), local.local());
                    });

  IntegrationResult result;
  MarkSet merged;
  for (const MarkSet& m : local) {
    m.merge_into(merged);
    m.add_to(result);
  }

  std::vector<uint32_t> order(merged.size());
  for (std::size_t j = 0; j < order.size(); ++j)
    order[j] = static_cast<uint32_t>(j);
  std::sort(order.begin(), order.end(),
            [&](uint32_t a, uint32_t b) { return merged.key(a) < merged.key(b); });

  std::size_t new_blocks = 0;
  for (const uint32_t j : order)
    new_blocks += grid.find_block(merged.key(j)) == nullptr ? 1 : 0;
  if (grid.would_exceed_memory(new_blocks))
    return reject(IntegrationStatus::kMemoryCapExceeded,
                  "scan needs " + std::to_string(new_blocks) +
                      " new blocks, which would exceed max_memory_bytes = " +
                      std::to_string(grid.config().max_memory_bytes));

  const std::size_t blocks_before = grid.num_blocks();
  for (const uint32_t j : order) {
    const auto& marks = merged.marks(j);
    const uint32_t index = grid.get_or_allocate(merged.key(j));
    bool changed = false;
    for (int i = 0; i < kBlockVoxels; ++i) {
      const uint8_t m = marks[static_cast<std::size_t>(i)];
      if (m == 0) continue;
      const bool hit = (m & kMarkOccupied) != 0;  // occupied wins over free
      changed |= grid.update_occupancy(index, i, hit);
      ++(hit ? result.voxels_hit : result.voxels_miss);
    }
    if (changed) result.blocks_changed.push_back(index);
  }
  result.blocks_allocated = grid.num_blocks() - blocks_before;
  std::sort(result.blocks_changed.begin(), result.blocks_changed.end());
  return result;
}

// ---- depth images: rays of a pixel tile share their walk near the camera ---------------
//
// All rays of a depth image start at the camera. Over a rectangle of pixels the rays'
// slopes d_p / d_m are linear-fractional in (u, v), so their extremes over the rectangle are
// at its corner pixels; where the four corner rays lie in the same cell on both faces of a
// slab (and at most one of p, q changes inside it), every ray of the rectangle visits
// exactly those voxels of the slab. A quadtree over 16 x 16 pixel tiles walks such shared
// slabs once per node, for as long as every ray of the node is known to be longer (min
// length from a pyramid, min cos of the walking axis from the corners), then splits; single
// pixels finish with their own slab walk. The voxels marked are those of the per-ray slab
// walk (up to rounding at cell faces); near the camera one node stands for hundreds of rays.

/// The rays of one root tile and their min-length pyramid (squared, in voxel units).
struct TileRays {
  std::array<Segment, kTile * kTile> seg;
  std::array<uint8_t, kTile * kTile> valid{};
  std::array<float, kTile * kTile + 64 + 16 + 4 + 1> min_len2{};  // levels 0..4
  static constexpr int kLevelOffset[kTileLevels + 1] = {0, kTile* kTile, kTile* kTile + 64,
                                                        kTile* kTile + 80, kTile* kTile + 84};
  [[nodiscard]] float& len2(int level, int x, int y) {
    return min_len2[static_cast<std::size_t>(kLevelOffset[level] + y * (kTile >> level) + x)];
  }
};

class TileWalker {
 public:
  TileWalker(const DepthScan& scan, int tile_x, int tile_y, Marker& mk)
      : scan_(scan), u0_(tile_x * kTile), v0_(tile_y * kTile), mk_(mk) {}

  void run() {
    gather();
    node(kTileLevels, 0, 0, -1, 0, 0, 0);
  }

 private:
  void gather() {
    constexpr float kInf = std::numeric_limits<float>::infinity();
    const Vec3d o = scan_.ctx.origin;
    for (int y = 0; y < kTile; ++y) {
      for (int x = 0; x < kTile; ++x) {
        const int iu = u0_ + x, iv = v0_ + y;
        const std::size_t j = static_cast<std::size_t>(y * kTile + x);
        t_.valid[j] = 0;
        t_.len2(0, x, y) = kInf;
        if (iu >= scan_.lattice_w || iv >= scan_.lattice_h) continue;
        const int u = iu * scan_.stride, v = iv * scan_.stride;
        const double z = scan_.depth.ptr<float>(v)[u];
        if (!std::isfinite(z) || z <= 0.0) {
          ++mk_.marks().skipped;
          continue;
        }
        const Vec3d p_C = scan_.K.unproject(u, v) * z;
        if (!prepare(scan_.ctx, o + scan_.R * p_C, mk_.marks(), t_.seg[j])) continue;
        t_.valid[j] = 1;
        const double l2 = (t_.seg[j].b - scan_.s).squaredNorm();
        t_.len2(0, x, y) =
            std::nextafter(static_cast<float>(l2), 0.0f);  // rounded down: a lower bound
      }
    }
    for (int level = 1; level <= kTileLevels; ++level) {
      const int n = kTile >> level;
      for (int y = 0; y < n; ++y)
        for (int x = 0; x < n; ++x)
          t_.len2(level, x, y) = std::min(
              std::min(t_.len2(level - 1, 2 * x, 2 * y), t_.len2(level - 1, 2 * x + 1, 2 * y)),
              std::min(t_.len2(level - 1, 2 * x, 2 * y + 1),
                       t_.len2(level - 1, 2 * x + 1, 2 * y + 1)));
    }
  }

  /// Node (x, y) at `level` (2^level pixels square). m < 0: no shared walk yet (the rays are
  /// at the camera); otherwise they share walking axis m and enter slab i in cell (kp, kq).
  void node(int level, int x, int y, int m, int32_t i, int32_t kp, int32_t kq) {
    if (t_.len2(level, x, y) == std::numeric_limits<float>::infinity()) return;  // no valid ray
    const int size = 1 << level;
    const int ax0 = x * size, ay0 = y * size;  // in the tile
    if (level == 0) {
      const Segment& sg = t_.seg[static_cast<std::size_t>(ay0 * kTile + ax0)];
      if (m < 0) {
        walk_segment(sg.a, sg.b, sg.end_mark, mk_);
      } else {
        const Axes ax = axes_for(m);
        const Vec3d d = sg.b - sg.a;
        walk_slabs(ax, sg.a, sg.b, d[ax.p] / d[ax.m], d[ax.q] / d[ax.m], i, kp, kq, sg.end_mark,
                   mk_);
      }
      return;
    }
    if (scan_.ctx.origin_inside) shared_walk(level, x, y, m, i, kp, kq);
    for (int c = 0; c < 4; ++c)
      node(level - 1, 2 * x + (c & 1), 2 * y + (c >> 1), m, i, kp, kq);
  }

  /// Walks the slabs all rays of the node share; leaves m, i, kp, kq where they diverge.
  void shared_walk(int level, int x, int y, int& m, int32_t& i, int32_t& kp, int32_t& kq) {
    const int size = 1 << level;
    const int iu0 = u0_ + x * size, iv0 = v0_ + y * size;
    const int iu1 = std::min(iu0 + size, scan_.lattice_w) - 1,
              iv1 = std::min(iv0 + size, scan_.lattice_h) - 1;
    const Vec3d c[4] = {scan_.direction(iu0, iv0), scan_.direction(iu1, iv0),
                        scan_.direction(iu0, iv1), scan_.direction(iu1, iv1)};
    const Vec3d& s = scan_.s;
    int mm = m;
    if (mm < 0) mm = dominant_axis(c[0] + c[1] + c[2] + c[3]);
    const Axes ax = axes_for(mm);
    const double sign = c[0][ax.m] > 0.0 ? 1.0 : -1.0;
    double sp[4], sq[4], min_cos2 = 1.0;
    for (int k = 0; k < 4; ++k) {
      const double dm = c[k][ax.m];
      if (!(dm * sign > 0.0)) return;  // the walking axis changes sign over the node
      sp[k] = c[k][ax.p] / dm;
      sq[k] = c[k][ax.q] / dm;
      if (std::abs(sp[k]) > 1.0 || std::abs(sq[k]) > 1.0) return;  // m is not dominant for all
      min_cos2 = std::min(min_cos2, 1.0 / (1.0 + sp[k] * sp[k] + sq[k] * sq[k]));
    }
    if (m < 0) {  // start at the camera
      m = mm;
      i = floor_to_int(s[ax.m]);
      kp = floor_to_int(s[ax.p]);
      kq = floor_to_int(s[ax.q]);
    }
    constexpr double kMargin = 1.0 - 1e-9;
    // Every ray of the node extends at least this far along m (squared, voxel units).
    const double reach2 = static_cast<double>(t_.len2(level, x, y)) * min_cos2 * kMargin;
    const auto sigma = static_cast<int32_t>(sign);
    int32_t key[3];
    for (;;) {
      const double X = sigma > 0 ? i + 1.0 : static_cast<double>(i);
      const double dist = sign * (X - s[ax.m]);
      if (!(dist * dist < reach2)) return;  // some ray may end in this slab
      const bool mp = ax.m < ax.p, mq = ax.m < ax.q;
      const int32_t kp_out =
          cell_on_exit_face(s[ax.p] + (X - s[ax.m]) * sp[0], sp[0] * sign, mp, kp);
      const int32_t kq_out =
          cell_on_exit_face(s[ax.q] + (X - s[ax.m]) * sq[0], sq[0] * sign, mq, kq);
      for (int k = 1; k < 4; ++k)
        if (cell_on_exit_face(s[ax.p] + (X - s[ax.m]) * sp[k], sp[k] * sign, mp, kp) != kp_out ||
            cell_on_exit_face(s[ax.q] + (X - s[ax.m]) * sq[k], sq[k] * sign, mq, kq) != kq_out)
          return;  // the rays part in this slab
      const bool dp = kp_out != kp, dq = kq_out != kq;
      if (std::abs(kp_out - kp) > 1 || std::abs(kq_out - kq) > 1) return;
      bool p_first = dp;
      if (dp && dq) {
        // Both change inside the slab. (face_p - s_p) sq - (face_q - s_q) sp is linear in the
        // slopes, whose signs are fixed over the node: if the corners agree on which crossing
        // comes first, so do all rays of the node.
        const double fp = std::max(kp, kp_out) - s[ax.p], fq = std::max(kq, kq_out) - s[ax.q];
        p_first = sign * fp / sp[0] <= sign * fq / sq[0];
        for (int k = 1; k < 4; ++k)
          if ((sign * fp / sp[k] <= sign * fq / sq[k]) != p_first) return;
      }
      key[ax.m] = i;
      key[ax.p] = kp;
      key[ax.q] = kq;
      mk_.mark(key, kMarkFree);
      if (dp && dq) {
        if (p_first)
          key[ax.p] = kp_out;
        else
          key[ax.q] = kq_out;
        mk_.mark(key, kMarkFree);
      }
      if (dp || dq) {
        key[ax.p] = kp_out;
        key[ax.q] = kq_out;
        mk_.mark(key, kMarkFree);
      }
      kp = kp_out;
      kq = kq_out;
      i += sigma;
    }
  }

  const DepthScan& scan_;
  int u0_, v0_;  // the tile's first lattice pixel
  Marker& mk_;
  TileRays t_;
};

}  // namespace

IntegrationResult integrate_tiles(VoxelGrid& grid, const DepthScan& scan) {
  const int tiles_x = (scan.lattice_w + kTile - 1) / kTile,
            tiles_y = (scan.lattice_h + kTile - 1) / kTile;
  return integrate(
      grid, static_cast<std::size_t>(tiles_x * tiles_y),
      [&](std::size_t t0, std::size_t t1, MarkSet& marks) {
        Marker mk(marks);
        for (std::size_t t = t0; t < t1; ++t)
          TileWalker(scan, static_cast<int>(t) % tiles_x, static_cast<int>(t) / tiles_x, mk).run();
      });
}

IntegrationResult integrate_rays(VoxelGrid& grid, const RayContext& ctx,
                                 std::span<const Vec3d> points_W) {
  constexpr std::size_t kChunk = 256;
  const std::size_t rows = (points_W.size() + kChunk - 1) / kChunk;
  return integrate(grid, rows, [&](std::size_t r0, std::size_t r1, MarkSet& marks) {
    Marker mk(marks);
    const std::size_t end = std::min(points_W.size(), r1 * kChunk);
    for (std::size_t i = r0 * kChunk; i < end; ++i)
      trace(ctx, points_W[i], mk);
  });
}

}  // namespace vsep::integration
