#include "vsep/kernels/gains.hpp"

#include <tbb/blocked_range.h>
#include <tbb/enumerable_thread_specific.h>
#include <tbb/parallel_for.h>
#include <tbb/parallel_invoke.h>

#ifdef __SSE2__
#include <emmintrin.h>
#endif

#include <algorithm>
#include <bit>
#include <cassert>
#include <limits>
#include <optional>
#include <stdexcept>
#include <string>
#include <type_traits>
#include <utility>
#include <vector>

#include "vsep/kernels/dda.hpp"
#include "vsep/kernels/detail/int_floor.hpp"
#include "vsep/kernels/grid_accessor.hpp"

namespace vsep {

/// A salient voxel that can contribute to eq. (11): occupied, labelled salient (not
/// inhibited), with its centre and S_m. Collected once per call (per batch for batches).
struct SalientPoint {
  Vec3d centre;
  double saliency;
  VoxelKey key;
};

/// The bounding balls of an index's buckets, as the arrays Frustum::may_intersect_balls takes:
/// ball i encloses bucket i's box.
struct BucketBalls {
  std::vector<double> x, y, z, radius;
  void clear() { x.clear(), y.clear(), z.clear(), radius.clear(); }
  /// The ball around `box`, with room for rounding (the box's corners would lie on it).
  void push_back(const Aabb& box) {
    const Vec3d centre = box.center();
    x.push_back(centre.x()), y.push_back(centre.y()), z.push_back(centre.z());
    radius.push_back(0.5 * box.size().norm() * (1.0 + 1e-6));
  }
  /// The indices of the balls that may meet the frustum, into kept (resized to fit).
  std::size_t cull(const Frustum& frustum, std::vector<uint32_t>& kept) const {
    if (kept.size() < radius.size()) kept.resize(radius.size());
    return frustum.may_intersect_balls(x.data(), y.data(), z.data(), radius.data(), radius.size(),
                                       kept.data());
  }
};

/// The salient points grouped by 8^3 block, each group with a bounding ball, so that a
/// viewpoint skips groups out of range or frustum with one test.
struct SalientIndex {
  struct Bucket {
    uint32_t begin, end;  // its points
  };
  std::vector<SalientPoint> points;  // sorted by block, then by key
  std::vector<Bucket> buckets;
  BucketBalls balls;  // buckets[i]'s ball, around its points' centres
};

/// The occupied voxels of a grid, grouped by 4^3 brick, each group with a bounding ball and
/// box: the occluders of the shadow scan (exploration_scan). The order is the grid's block
/// order; the scan only takes minima over it, so its results do not depend on the order.
struct OccupiedIndex {
  struct Bucket {
    uint32_t begin, end;  // its voxels' centres
    Aabb box;             // of the group's voxels (their boxes, not their centres)
  };
  std::vector<Vec3d> centres;
  std::vector<Bucket> buckets;
  BucketBalls balls;  // buckets[i]'s ball, around its box

  void build(const VoxelGrid& grid) {
    centres.clear();
    buckets.clear();
    balls.clear();
    const float lo_occ = grid.log_odds_occupied();
    // One group per 4^3 brick of a block: tighter balls than whole blocks cull more voxels.
    constexpr int kBrick = kBlockSide / 2;
    const Vec3d half = Vec3d::Constant(0.5 * grid.resolution());
    grid.for_each_block([&](const BlockKey& b, const VoxelBlock& block) {
      if (block.occupied_count == 0) return;  // (VoxelGrid keeps the count)
      for (int brick = 0; brick < 8; ++brick) {
        const int bx = (brick & 1) * kBrick, by = (brick >> 1 & 1) * kBrick,
                  bz = (brick >> 2) * kBrick;
        const auto begin = static_cast<uint32_t>(centres.size());
        Aabb box{Vec3d::Constant(std::numeric_limits<double>::infinity()),
                 Vec3d::Constant(-std::numeric_limits<double>::infinity())};
        for (int z = bz; z < bz + kBrick; ++z)
          for (int y = by; y < by + kBrick; ++y)
            for (int x = bx; x < bx + kBrick; ++x) {
              const int v = x + kBlockSide * (y + kBlockSide * z);  // local_index order
              if (!block.is_known(v) || block.log_odds[static_cast<std::size_t>(v)] < lo_occ)
                continue;
              const Vec3d c = grid.center_of(voxel_of(b, v));
              centres.push_back(c);
              box.min = box.min.cwiseMin(c);
              box.max = box.max.cwiseMax(c);
            }
        const auto end = static_cast<uint32_t>(centres.size());
        if (end > begin) {
          const Aabb voxels{box.min - half, box.max + half};
          buckets.push_back({begin, end, voxels});
          balls.push_back(voxels);
        }
      }
    });
  }
};

// Per-thread scratch. The visited set is a dense cube of 32-bit stamps centred on the
// viewpoint's voxel, large enough for every voxel a ray of length d_max can reach:
//   bits 31..24 epoch (1..255): the voxel was visited in this call when it matches;
//   bit 23      done: decided already, or can never count (outside V^E or the frustum);
//   bits 22..21 class: unknown 0, free 1, occupied 2;
//   bit 20      near: an occupied voxel lies in its 3x3x3 neighbourhood (itself included).
// The first visit reads the grid and fills the stamp; later rays read only the stamp. On
// epoch wrap-around the cube is cleared, once every 255 calls.
struct GainScratch {
  std::vector<uint32_t> stamps;
  uint32_t epoch = 0;
  std::vector<Vec3d> dir_W;     // per ray: world direction
  std::vector<Vec3d> inv_dir;   // per ray: 1 / direction, per axis
  std::vector<double> t_end_m;  // per ray: march length (0: ray skipped)
  SalientIndex salient;         // single saliency calls: the candidates
  struct NearVoxel {
    int64_t idx;  // in the visited cube
    double dist_sq_m2;
    uint32_t flags;  // class | kNearOccupied
  };
  std::vector<NearVoxel> near;  // exploration: eligible, non-occupied voxels of the near field
  struct Visited {
    int64_t idx;  // in the visited cube
    VoxelKey key;
  };
  std::vector<Visited> visited;   // exploration: eligible voxels first reached by a ray
  std::vector<float> min_depth;   // shadow scan: per pixel, a lower bound of occluder distance
  std::vector<uint32_t> kept;     // the buckets a frustum may meet (BucketBalls::cull)
  std::vector<VoxelKey> blocker;  // shadow scan: per pixel, the last walk's blocking voxel
  OccupiedIndex occupied;         // single shadow-scan calls: the occluders

  static constexpr uint32_t kMaxEpoch = 255;
  void next_epoch() { advance(stamps, epoch, kMaxEpoch); }
  /// The next epoch of a stamp cube (1..max_epoch): on wrap-around the cube is cleared, so
  /// that no stamp of an earlier call matches.
  static void advance(std::vector<uint32_t>& cube, uint32_t& current, uint32_t max_epoch) {
    if (++current > max_epoch) {
      std::fill(cube.begin(), cube.end(), 0u);
      current = 1;
    }
  }

  // The saliency kernel's own cube of the same size, for walks on the hash map (single calls,
  // and grids too large for the dense copy; allocated on the first such call; walks on the
  // dense copy read its bytes instead): it keeps only a class per voxel, so its epoch has 30
  // bits and the cube is cleared once every 2^30 calls instead of every 255 (the clears were
  // 9 % of the saliency gains' instructions in BM_PlanIteration/vsep).
  std::vector<uint32_t> saliency_stamps;  // epoch << 2 | class
  uint32_t saliency_epoch = 0;
  static constexpr uint32_t kMaxSaliencyEpoch = (1u << 30) - 1;
  void next_saliency_epoch(std::size_t cube_voxels) {
    if (saliency_stamps.size() != cube_voxels) {
      saliency_stamps.assign(cube_voxels, 0u);
      saliency_epoch = 0;
    }
    advance(saliency_stamps, saliency_epoch, kMaxSaliencyEpoch);
  }
};

namespace {

/// Radius of the near field the exploration kernel classifies directly instead of marching
/// every ray through it (see GainEvaluator::Impl::exploration).
constexpr double kNearFieldM = 1.0;  // 1.0 and 1.5 m measured within 1 % (callgrind)
// The shadow scan's certain occlusion: a line of sight through a voxel shrunk by this much
// (relative to r) passes through its inside by far more than the walk's rounding.
constexpr double kBlockerMargin = 1e-6;
constexpr int kStampMargin = 2;              // voxels beyond ceil(d_max / r) in the visited cube
constexpr double kMaxRangeInVoxels = 256.0;  // d_max / r; a cube is then 517^3 x 4 B (two
                                             // per thread once it computes a saliency gain
                                             // on the hash map)

[[noreturn]] void fail(const std::string& what) {
  throw std::invalid_argument("GainConfig." + what);
}

bool finite_positive(double v) {
  return std::isfinite(v) && v > 0.0;
}

/// Distance from p to the box (0 inside).
double distance_to_box(const Vec3d& p, const Aabb& box) {
  const Vec3d below = (box.min - p).cwiseMax(0.0);
  const Vec3d above = (p - box.max).cwiseMax(0.0);
  return (below + above).norm();
}

/// Parameter where the ray o + t d (t >= 0) leaves the box, or -1 when it misses it;
/// inv_d = 1 / d per axis (±inf where d is 0).
double exit_parameter(const Vec3d& o, const Vec3d& d, const Vec3d& inv_d, const Vec3d& lo,
                      const Vec3d& hi) {
  double t_in = 0.0, t_out = std::numeric_limits<double>::infinity();
  for (int a = 0; a < 3; ++a) {
    if (d[a] == 0.0) {
      if (o[a] < lo[a] || o[a] > hi[a]) return -1.0;
      continue;
    }
    const double inv = inv_d[a];
    double ta = (lo[a] - o[a]) * inv, tb = (hi[a] - o[a]) * inv;
    if (ta > tb) std::swap(ta, tb);
    t_in = std::max(t_in, ta);
    t_out = std::min(t_out, tb);
  }
  return t_in <= t_out ? t_out : -1.0;
}

constexpr uint32_t kUnknown = 0, kFree = 1, kOccupied = 2;  // voxel classes in the stamps
/// Flag next to the class (Classes::classify): an occupied voxel lies in the voxel's 3x3x3
/// neighbourhood (itself included). A ray that has passed such a voxel no longer counts on
/// its own; the voxels it alone reaches are decided by their own line of sight (exploration()).
constexpr uint32_t kNearOccupied = 4;
/// Classes that block a line of sight (bit c for class c): occupied for the exploration gain
/// (NBVP), unknown and occupied for the saliency gain (the released VSEP).
constexpr uint32_t kBlocksExploration = 1u << kOccupied;
constexpr uint32_t kBlocksSaliency = 1u << kOccupied | 1u << kUnknown;

/// Class of voxel k, read from its block (inlined; GridAccessor::state also derives the
/// saliency label, which the marches do not need).
inline uint32_t voxel_class(GridAccessor& acc, float log_odds_occupied, const VoxelKey& k) {
  const VoxelBlock* b = acc.block(block_of(k));
  if (b == nullptr) return kUnknown;
  const int i = local_index(k);
  if (!b->is_known(i)) return kUnknown;
  return b->log_odds[static_cast<std::size_t>(i)] >= log_odds_occupied ? kOccupied : kFree;
}

/// Voxel classes through the grid's hash map (single calls).
class AccessorClasses {
 public:
  explicit AccessorClasses(const VoxelGrid& grid) : acc_(grid), lo_occ_(grid.log_odds_occupied()) {}
  uint32_t operator()(const VoxelKey& k) { return voxel_class(acc_, lo_occ_, k); }
  /// Class | kNearOccupied (27 lookups; the dense copy stores the flag instead).
  uint32_t classify(const VoxelKey& k) {
    const uint32_t cls = (*this)(k);
    if (cls == kOccupied) return cls | kNearOccupied;
    for (int32_t dz = -1; dz <= 1; ++dz)
      for (int32_t dy = -1; dy <= 1; ++dy)
        for (int32_t dx = -1; dx <= 1; ++dx)
          if ((*this)(VoxelKey{k.x + dx, k.y + dy, k.z + dz}) == kOccupied)
            return cls | kNearOccupied;
    return cls;
  }

 private:
  GridAccessor acc_;
  float lo_occ_;
};

}  // namespace

/// Dense voxel classes over the box of allocated blocks (every voxel outside is unknown):
/// one byte per voxel, so a lookup is an index computation instead of a hash probe.
struct DenseClasses {
  /// Larger boxes (maps of hundreds of metres at fine resolution) are not copied; the
  /// kernels then classify through the grid's hash map as the single calls do.
  static constexpr std::size_t kMaxBytes = std::size_t{64} << 20;
  /// Per voxel: class (bits 0-1) | kNearOccupied. The box has one voxel of margin around
  /// the allocated blocks, so that the unknown voxels next to an occupied voxel on a block
  /// of the boundary carry the flag too; every voxel outside the box is unknown, no flag.
  /// After the box, kReadPad bytes (unknown, read by no lookup) keep a load of kReadPad bytes
  /// at any voxel of the box inside the buffer (row_classes).
  std::vector<uint8_t> cls;
  static constexpr std::size_t kReadPad = 16;
  VoxelKey lo{0, 0, 0};
  uint32_t nx = 0, ny = 0, nz = 0;
  bool dense = true;  // false: too large, use AccessorClasses

  DenseClasses() = default;  // no box: every voxel unknown
  explicit DenseClasses(const VoxelGrid& grid) {
    if (grid.num_blocks() == 0) return;
    BlockKey bmin = grid.block_key(0), bmax = bmin;
    grid.for_each_block([&](const BlockKey& b, const VoxelBlock&) {
      bmin = {std::min(bmin.x, b.x), std::min(bmin.y, b.y), std::min(bmin.z, b.z)};
      bmax = {std::max(bmax.x, b.x), std::max(bmax.y, b.y), std::max(bmax.z, b.z)};
    });
    lo = {bmin.x * kBlockSide - 1, bmin.y * kBlockSide - 1, bmin.z * kBlockSide - 1};
    nx = static_cast<uint32_t>((bmax.x - bmin.x + 1) * kBlockSide + 2);
    ny = static_cast<uint32_t>((bmax.y - bmin.y + 1) * kBlockSide + 2);
    nz = static_cast<uint32_t>((bmax.z - bmin.z + 1) * kBlockSide + 2);
    const std::size_t bytes = static_cast<std::size_t>(nx) * ny * nz;
    if (bytes > kMaxBytes) {
      dense = false;
      nx = ny = nz = 0;
      return;
    }
    cls.assign(bytes + kReadPad, static_cast<uint8_t>(kUnknown));
    const float lo_occ = grid.log_odds_occupied();
    std::vector<std::size_t> occupied;
    grid.for_each_block([&](const BlockKey& b, const VoxelBlock& block) {
      // Local index v = x + 8 y + 64 z (voxel_key.hpp): rows of 8 voxels are contiguous in
      // both the block and the dense box.
      const std::size_t base = index(voxel_of(b, 0));
      for (int v = 0; v < kBlockVoxels; ++v) {
        if (!block.is_known(v)) continue;
        const auto x = static_cast<std::size_t>(v & (kBlockSide - 1));
        const auto y = static_cast<std::size_t>((v >> kBlockShift) & (kBlockSide - 1));
        const auto z = static_cast<std::size_t>(v >> (2 * kBlockShift));
        const std::size_t i = base + (z * ny + y) * nx + x;
        const bool occ = block.log_odds[static_cast<std::size_t>(v)] >= lo_occ;
        cls[i] = static_cast<uint8_t>(occ ? kOccupied : kFree);
        if (occ) occupied.push_back(i);
      }
    });
    // Every occupied voxel lies inside the margin, so its 26 neighbours are in the box.
    const std::size_t sy = nx, sz = static_cast<std::size_t>(nx) * ny;
    for (const std::size_t i : occupied)
      for (std::size_t z = i - sz; z <= i + sz; z += sz)
        for (std::size_t y = z - sy; y <= z + sy; y += sy)
          for (std::size_t x = y - 1; x <= y + 1; ++x)
            cls[x] |= static_cast<uint8_t>(kNearOccupied);
  }
  [[nodiscard]] std::size_t index(const VoxelKey& k) const {
    return (static_cast<std::size_t>(k.z - lo.z) * ny + static_cast<std::size_t>(k.y - lo.y)) * nx +
           static_cast<std::size_t>(k.x - lo.x);
  }
  /// The key of the voxel at index i (the inverse of index()).
  [[nodiscard]] VoxelKey key_of(std::size_t i) const {
    const std::size_t row = i / nx;
    return {lo.x + static_cast<int32_t>(i - row * nx), lo.y + static_cast<int32_t>(row % ny),
            lo.z + static_cast<int32_t>(row / ny)};
  }
  [[nodiscard]] bool contains(const VoxelKey& k) const {
    return static_cast<uint32_t>(k.x - lo.x) < nx && static_cast<uint32_t>(k.y - lo.y) < ny &&
           static_cast<uint32_t>(k.z - lo.z) < nz;
  }
  /// Class | kNearOccupied.
  [[nodiscard]] uint32_t classify(const VoxelKey& k) const {
    // Unsigned wrap-around turns the two range tests per axis into one.
    const auto x = static_cast<uint32_t>(k.x - lo.x), y = static_cast<uint32_t>(k.y - lo.y),
               z = static_cast<uint32_t>(k.z - lo.z);
    if (x >= nx || y >= ny || z >= nz) return kUnknown;
    return cls[(static_cast<std::size_t>(z) * ny + y) * nx + x];
  }
  [[nodiscard]] uint32_t operator()(const VoxelKey& k) const { return classify(k) & 3u; }
};

namespace {

using detail::ceil_to_int;
using detail::floor_to_int;

/// The line-of-sight definition itself, as the exhaustive references evaluate it: no voxel of a
/// blocking class (occupied; for the saliency gain also unknown) other than k on
/// vsep::traverse's walk from the viewpoint o to c, the centre of k.
/// With `blocker`, a blocked walk stores the voxel that blocked it there.
template <class Classes>
bool line_of_sight_clear(const Vec3d& o, const Vec3d& c, const VoxelKey& k, double inv_r,
                         Classes& classes, uint32_t blocking = kBlocksExploration,
                         VoxelKey* blocker = nullptr) {
  bool clear = true;
  traverse(o, c, inv_r, [&](const VoxelKey& v) {
    if (v == k) return false;
    clear = (blocking >> classes(v) & 1u) == 0;
    if (!clear && blocker != nullptr) *blocker = v;
    return clear;
  });
  return clear;
}

/// The viewpoint's half of every line of sight's set-up (the shadow scan walks a few hundred
/// per viewpoint): detail::DdaWalk's start half, and the start voxel's place in the dense box.
struct WalkStart {
  Vec3d o;
  detail::DdaStart dda;
  bool in_box = false;  // the start voxel lies in the dense box
  int64_t idx = 0;      // its index there

  WalkStart(const Vec3d& origin, double inv_r, const DenseClasses& classes)
      : o(origin), dda(origin, inv_r) {
    const VoxelKey k{dda.key[0], dda.key[1], dda.key[2]};
    in_box = classes.contains(k);
    if (in_box) idx = static_cast<int64_t>(classes.index(k));
  }
};

/// The same on the dense copy: the same walk (detail::DdaWalk's set-up, arithmetic and tie
/// order, so the same voxels), with the per-axis state in scalars and an index into the box
/// stepped instead of a key built and range-tested per voxel. With t_skip > 0 the voxels the
/// walk enters at a segment parameter t < t_skip are not read (the caller knows that none of
/// them is occupied): each axis first takes its own face crossings below t_skip. Every axis's
/// parameters come from its own additions only, and the walk takes crossings in the order of
/// their parameters, so the state reached is exactly the walk's after all crossings below
/// t_skip, bit for bit, and the rest of the walk is unchanged.
/// A walk that leaves the box ends there, clear, when unknown voxels do not block: every voxel
/// outside the box is unknown, and the walk does not come back (its key moves one way per
/// axis). On the generic walk such walks took about a third of the walks' cycles
/// (bench/README.md, round 8).
bool line_of_sight_clear(const WalkStart& from, const Vec3d& c, const VoxelKey& k, double inv_r,
                         const DenseClasses& classes, double t_skip = 0.0,
                         uint32_t blocking = kBlocksExploration, VoxelKey* blocker = nullptr) {
  // A walk from the box to a voxel in it stays in it (the box is convex); one from the box to
  // a voxel outside leaves it once. Else the generic walk.
  const bool target_in = classes.contains(k);
  if (!from.in_box || (!target_in && (blocking >> kUnknown & 1u) != 0))
    return line_of_sight_clear<const DenseClasses>(from.o, c, k, inv_r, classes, blocking, blocker);
  const detail::DdaWalk w(from.dda, c, inv_r);
  const uint8_t* const cls = classes.cls.data();
  const int64_t target = target_in ? static_cast<int64_t>(classes.index(k)) : -1;
  const int64_t sx = w.step[0], sy = w.step[1] * static_cast<int64_t>(classes.nx),
                sz = w.step[2] * static_cast<int64_t>(classes.nx) * classes.ny;
  // Face crossings left per axis: to its end key (DdaWalk stops an axis there) or out of the
  // box, whichever comes first; `out`: the last of them leaves the box (never for a target
  // in the box, whose keys lie between the start's and the box's far side on every axis).
  const int32_t box_lo[3] = {classes.lo.x, classes.lo.y, classes.lo.z};
  const int64_t box_n[3] = {classes.nx, classes.ny, classes.nz};
  int64_t left[3];
  bool out[3];
  for (int a = 0; a < 3; ++a) {
    const int64_t to_end = std::abs(static_cast<int64_t>(w.end_key[a]) - w.key[a]);
    const int64_t to_exit = w.step[a] > 0   ? box_lo[a] + box_n[a] - w.key[a]
                            : w.step[a] < 0 ? int64_t{w.key[a]} - box_lo[a] + 1
                                            : std::numeric_limits<int64_t>::max();
    out[a] = to_exit <= to_end;
    left[a] = std::min(to_end, to_exit);
  }
  int64_t lx = left[0], ly = left[1], lz = left[2];
  const bool ox = out[0], oy = out[1], oz = out[2];
  double tx = w.t_max[0], ty = w.t_max[1], tz = w.t_max[2];
  const double dx = w.t_delta[0], dy = w.t_delta[1], dz = w.t_delta[2];
  constexpr double kInf = std::numeric_limits<double>::infinity();
  int64_t idx = from.idx;
  // One crossing of an axis: steps the index; the axis's last crossing stops the axis (t =
  // inf) and returns whether it left the box, which ends the walk, clear.
  auto cross = [&](int64_t & l, bool leaves, double& t, double d, int64_t s)
      __attribute__((always_inline)) {
    idx += s;
    if (--l != 0) {
      t += d;
      return false;
    }
    t = kInf;
    return leaves;
  };
  if (t_skip > 0.0) {  // as the loop below steps, per axis (an axis at its end key has t = inf)
    while (tx < t_skip)
      if (cross(lx, ox, tx, dx, sx)) return true;
    while (ty < t_skip)
      if (cross(ly, oy, ty, dy, sy)) return true;
    while (tz < t_skip)
      if (cross(lz, oz, tz, dz, sz)) return true;
  }
  for (;;) {
    if (idx == target) return true;
    if ((blocking >> (cls[idx] & 3u) & 1u) != 0) {
      if (blocker != nullptr) *blocker = classes.key_of(static_cast<std::size_t>(idx));
      return false;
    }
    if (lx + ly + lz == 0) return true;
    bool left_box;
    if (tx <= ty ? tx <= tz : false)  // ties x before y before z, as DdaWalk::advance
      left_box = cross(lx, ox, tx, dx, sx);
    else if (ty <= tz)
      left_box = cross(ly, oy, ty, dy, sy);
    else
      left_box = cross(lz, oz, tz, dz, sz);
    if (left_box) return true;
  }
}

/// True when the segment a -> b meets the closed cube of centre m and half side h: the
/// separating-axis test (the three box axes and their cross products with the segment), no
/// divisions.
[[gnu::always_inline]] inline bool segment_meets_cube(const Vec3d& a, const Vec3d& b,
                                                      const Vec3d& m, double h) {
  const double vx = 0.5 * (b.x() - a.x()), vy = 0.5 * (b.y() - a.y()),
               vz = 0.5 * (b.z() - a.z());  // half the segment
  const double px = 0.5 * (a.x() + b.x()) - m.x(), py = 0.5 * (a.y() + b.y()) - m.y(),
               pz = 0.5 * (a.z() + b.z()) - m.z();  // its midpoint, relative to the cube
  const double ax = std::abs(vx), ay = std::abs(vy), az = std::abs(vz);
  if (std::abs(px) > h + ax || std::abs(py) > h + ay || std::abs(pz) > h + az) return false;
  return std::abs(py * vz - pz * vy) <= h * (ay + az) &&
         std::abs(pz * vx - px * vz) <= h * (ax + az) &&
         std::abs(px * vy - py * vx) <= h * (ax + ay);
}

/// Bit i set when the class (bits 0-1) of p[i], i < 16, has its bit in class_mask: the row
/// scan's sixteen voxels at a time. Reads 16 bytes (DenseClasses::kReadPad).
[[gnu::always_inline]] inline uint32_t row_classes(const uint8_t* p, uint32_t class_mask) {
  static_assert(DenseClasses::kReadPad >= 16);
#ifdef __SSE2__
  const __m128i c =
      _mm_and_si128(_mm_loadu_si128(reinterpret_cast<const __m128i*>(p)), _mm_set1_epi8(3));
  __m128i hit = _mm_setzero_si128();
  for (uint32_t k = 0; k < 3; ++k)  // the loop-invariant branches of the three classes
    if ((class_mask >> k & 1u) != 0)
      hit = _mm_or_si128(hit, _mm_cmpeq_epi8(c, _mm_set1_epi8(static_cast<char>(k))));
  return static_cast<uint32_t>(_mm_movemask_epi8(hit));
#else
  uint32_t bits = 0;  // (class 3 does not occur; its mask bit is ignored, as above)
  for (uint32_t i = 0; i < 16; ++i)
    bits |= ((class_mask & 7u) >> (p[i] & 3u) & 1u) << i;
  return bits;
#endif
}

/// One line of sight from o (the set-up of both halves per call).
bool line_of_sight_clear(const Vec3d& o, const Vec3d& c, const VoxelKey& k, double inv_r,
                         const DenseClasses& classes, double t_skip = 0.0,
                         uint32_t blocking = kBlocksExploration) {
  return line_of_sight_clear(WalkStart(o, inv_r, classes), c, k, inv_r, classes, t_skip, blocking);
}

/// Set-up of one axis of an Amanatides-Woo walk from point p along direction component u
/// (inv_u = 1 / u), voxels of side r, current key k: parameter t of the next face crossing,
/// parameter d per voxel, key step st and visited-cube index step is. The walks keep their
/// per-axis state in scalars (registers) and break ties x, then y, then z, as
/// vsep::traverse does; with r = 1 in voxel units the arithmetic is traverse's exactly.
inline void dda_axis(double u, double inv_u, double p, int32_t k, double r, int64_t stride,
                     double& t, double& d, int32_t& st, int64_t& is) {
  if (u > 0.0) {
    st = 1, is = stride, d = r * inv_u, t = ((k + 1) * r - p) * inv_u;
  } else if (u < 0.0) {
    st = -1, is = -stride, d = -r * inv_u, t = (k * r - p) * inv_u;
  } else {
    st = 0, is = 0, d = t = std::numeric_limits<double>::infinity();
  }
}

inline bool key_in(const VoxelKey& k, const VoxelKey& lo, const VoxelKey& hi) {
  return k.x >= lo.x && k.y >= lo.y && k.z >= lo.z && k.x <= hi.x && k.y <= hi.y && k.z <= hi.z;
}

}  // namespace

void validate(const GainConfig& c) {
  validate(c.camera, "GainConfig.camera");
  if (!finite_positive(c.resolution_m)) fail("resolution_m must be finite and > 0");
  if (c.resolution_m >= 0.5 * c.camera.max_range_m)
    fail("resolution_m must be < camera.max_range_m / 2");
  if (c.camera.max_range_m / c.resolution_m > kMaxRangeInVoxels)
    fail(
        "camera.max_range_m / resolution_m must be <= 256 (the per-thread visited cube holds "
        "(2 d/r + 5)^3 stamps)");
  const ExplorationWeights& w = c.weights;
  if (!std::isfinite(w.unmapped) || !std::isfinite(w.occupied) || !std::isfinite(w.free))
    fail("weights must be finite");
  if (!std::isfinite(c.tau) || c.tau < 0.0) fail("tau must be finite and >= 0");
  if (!finite_positive(c.fx)) fail("fx must be finite and > 0");
  if (!finite_positive(c.fy)) fail("fy must be finite and > 0");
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

template <class Classes>
ExplorationCounts GainEvaluator::Impl::exploration(const VoxelGrid& grid, Classes& classes,
                                                   const State4& xi, GainScratch& s) const {
  ExplorationCounts counts;
  if (sees_nothing(grid, xi)) return counts;
  const Frustum frustum(config.camera, R_B_C, xi);
  const Vec3d& o = xi.position;
  const double r = grid.resolution();
  const double length = rays.length_m();

  // Phase 1: world directions and march lengths. Rays end at d_max or where they leave the
  // box of V^E voxels (nothing beyond can count; a ray cannot re-enter a box). A MapScene
  // would cut t_end_m at the first occupied voxel here (see the header).
  const VoxelKey bmin = grid.bounds_min_key(), bmax = grid.bounds_max_key();
  const Vec3d lo(bmin.x * r, bmin.y * r, bmin.z * r);
  const Vec3d hi((bmax.x + 1) * r, (bmax.y + 1) * r, (bmax.z + 1) * r);
  const double cos_yaw = std::cos(xi.yaw_rad), sin_yaw = std::sin(xi.yaw_rad);
  const std::vector<Vec3d>& dir_B = rays.directions_B();
  for (std::size_t i = 0; i < dir_B.size(); ++i) {
    const Vec3d& b = dir_B[i];
    const Vec3d u(cos_yaw * b.x() - sin_yaw * b.y(), sin_yaw * b.x() + cos_yaw * b.y(), b.z());
    s.dir_W[i] = u;
    s.inv_dir[i] = Vec3d(1.0 / u.x(), 1.0 / u.y(), 1.0 / u.z());
    const double t_exit = exit_parameter(o, u, s.inv_dir[i], lo, hi);
    s.t_end_m[i] = t_exit <= 0.0 ? 0.0 : std::min(length, t_exit);
  }

  // Phase 2: march, classify each voxel on its first visit, stop at the first occupied one.
  // Which voxels a ray may count: an occupied voxel is flagged together with its 3x3x3
  // neighbourhood ("near", kNearOccupied), and a ray becomes "suspect" once it has left a
  // flagged voxel. A ray that is not suspect counts every voxel it enters, and that count is
  // the line-of-sight definition's: suppose the ray enters v at the point e (|e - c| <=
  // √3 r / 2, c the centre of v; the camera at the origin) while an occupied o != v blocks the
  // centre line at p = λ c, λ < 1. The ray's point λ e lies before e, so outside v, and within
  // λ |e - c| < r of p, so in a voxel of o's neighbourhood, which the ray left before it
  // entered v (or it was stopped at o itself): the ray was suspect. The voxels entered only by
  // suspect rays are decided after the marches by the centre line itself
  // (line_of_sight_clear, the reference's test). What remains approximate: a voxel whose
  // centre line is clear but that no unblocked ray enters (a line of sight through a gap
  // narrower than the ray spacing) is missed. In an empty map every voxel centre in the
  // frustum is entered (ray_set.hpp), so none is missed.
  s.next_epoch();
  s.visited.clear();
  constexpr uint32_t kEpochShift = 24, kDone = 1u << 23, kClassShift = 21, kNear = 1u << 20;
  const uint32_t epoch_bits = s.epoch << kEpochShift;
  // Fast path test: visited in this call, done, class unknown or free (bit 22 clear), and
  // while the ray is not suspect, not near-occupied.
  constexpr uint32_t kFastMask = 0xFFu << kEpochShift | kDone | (2u << kClassShift);
  const uint32_t fast_value = epoch_bits | kDone;
  const double inv_r = grid.inv_resolution();
  const VoxelKey k0 = grid.key_of(o);
  const int32_t bx = k0.x - half, by = k0.y - half, bz = k0.z - half;
  const int64_t stride[3] = {1, side, static_cast<int64_t>(side) * side};
  const int64_t idx0 = (static_cast<int64_t>(k0.z - bz) * side + (k0.y - by)) * side + (k0.x - bx);
  uint32_t* const stamps = s.stamps.data();
  uint32_t n[3] = {0, 0, 0};

  // Phase 2a: the clear near field. Near the camera every voxel is crossed by many rays (at
  // 0.5 m a voxel by ~100 of them), most of the march. If no occupied voxel lies within
  // distance t_clear of the camera anywhere a ray can pass, (i) every eligible voxel with
  // centre distance |c| <= t_clear has a clear line of sight (it lies in a ball no occupied
  // voxel touches) and is counted here directly; (ii) every other voxel is entered by any
  // ray through it at a parameter > |c| - √3 r / 2 > t_clear - r, so no entry is lost; and
  // (iii) the point λ e of phase 2's argument lies at a ray parameter > t_clear - √3 r / 2
  // (every occupied point is beyond t_clear), so no flag is lost either (the near-field
  // stamps keep theirs). So the rays may start at t_start = t_clear - r: what is counted is
  // still exactly {voxels some ray reaches} ∩ {clear line of sight}, plus the near field (the
  // suspect logic only decides which of them need the walk), up to the rounding of exact edge
  // crossings. Rays leave the FoV pyramid by less than 2R (outermost rows), hence the
  // clearance test inflates each voxel by `margin`. Voxels are enumerated in the box of the
  // near pyramid; the nearest occupied centre bounds t_clear.
  double t_start = 0.0;
  {
    const double near_m = std::min(kNearFieldM, length);
    const double half_diag = 0.5 * std::sqrt(3.0) * r;
    const double margin = half_diag + near_m * std::sin(2.0 * rays.covering_radius_rad());
    CameraModel near_camera = config.camera;
    near_camera.max_range_m = near_m;
    const Aabb box = Frustum(near_camera, R_B_C, xi).bounding_box().expanded(margin);
    const VoxelKey klo = grid.key_of(box.min), khi = grid.key_of(box.max);
    const int32_t x0 = std::max(klo.x, k0.x - half + 1), x1 = std::min(khi.x, k0.x + half - 1);
    const int32_t y0 = std::max(klo.y, k0.y - half + 1), y1 = std::min(khi.y, k0.y + half - 1);
    const int32_t z0 = std::max(klo.z, k0.z - half + 1), z1 = std::min(khi.z, k0.z + half - 1);
    double occ_sq = (near_m + margin) * (near_m + margin);  // nearest occupied centre so far
    s.near.clear();
    for (int32_t z = z0; z <= z1; ++z) {
      const double dz = (z + 0.5) * r - o.z();
      for (int32_t y = y0; y <= y1; ++y) {
        const double dy = (y + 0.5) * r - o.y();
        const double dzy_sq = dz * dz + dy * dy;
        if (dzy_sq >= occ_sq) continue;
        int64_t idx = (static_cast<int64_t>(z - bz) * side + (y - by)) * side + (x0 - bx);
        for (int32_t x = x0; x <= x1; ++x, ++idx) {
          const double dx = (x + 0.5) * r - o.x();
          const double d_sq = dzy_sq + dx * dx;
          // Farther than the nearest occupied centre: cannot lower it, and cannot be counted
          // here (t_clear < that distance).
          if (d_sq >= occ_sq) continue;
          const VoxelKey k{x, y, z};
          const Vec3d c = grid.center_of(k);  // as the march computes it
          if (!frustum.may_intersect_ball(c, margin)) continue;
          const uint32_t flags = classes.classify(k);
          if ((flags & 3u) == kOccupied) {
            occ_sq = d_sq;
          } else if (key_in(k, bmin, bmax) && frustum.contains(c)) {
            s.near.push_back({idx, d_sq, flags});
          }
        }
      }
    }
    const double t_clear = std::min(near_m, std::sqrt(occ_sq) - half_diag);
    if (t_clear > 2.0 * r && !check_every_count) {  // below, the march is cheap anyway
      const double t_clear_sq = t_clear * t_clear;
      for (const GainScratch::NearVoxel& v : s.near) {
        if (v.dist_sq_m2 > t_clear_sq) continue;
        const uint32_t cls = v.flags & 3u;
        ++n[cls];
        // The flag is kept: a ray passing this voxel near an occupied one becomes suspect.
        stamps[v.idx] =
            epoch_bits | kDone | cls << kClassShift | ((v.flags & kNearOccupied) != 0 ? kNear : 0u);
      }
      t_start = t_clear - r;
    }
  }

  for (std::size_t i = 0; i < dir_B.size(); ++i) {
    const double t_end = s.t_end_m[i];
    if (t_end <= t_start) continue;
    const Vec3d& u = s.dir_W[i];
    // Amanatides-Woo from the viewpoint's voxel; plain scalars keep the walk in registers.
    double tx, ty, tz, dx, dy, dz;
    int32_t sx, sy, sz;
    int64_t ix, iy, iz;
    const Vec3d& inv_u = s.inv_dir[i];
    // From the camera's voxel, or from the voxel of o + t_start u past the clear near field.
    const VoxelKey ks = t_start > 0.0 ? grid.key_of(o + t_start * u) : k0;
    dda_axis(u.x(), inv_u.x(), o.x(), ks.x, r, stride[0], tx, dx, sx, ix);
    dda_axis(u.y(), inv_u.y(), o.y(), ks.y, r, stride[1], ty, dy, sy, iy);
    dda_axis(u.z(), inv_u.z(), o.z(), ks.z, r, stride[2], tz, dz, sz, iz);
    int32_t kx = ks.x, ky = ks.y, kz = ks.z;
    int64_t idx =
        idx0 + (ks.x - k0.x) * stride[0] + (ks.y - k0.y) * stride[1] + (ks.z - k0.z) * stride[2];
    // Until the ray is suspect, flagged voxels take the slow path (to make it suspect).
    bool suspect = check_every_count;
    uint32_t fast_mask = suspect ? kFastMask : kFastMask | kNear;
    for (;;) {
      assert(idx >= 0 && static_cast<std::size_t>(idx) < s.stamps.size());
      uint32_t stamp = stamps[idx];
      if ((stamp & fast_mask) != fast_value) {
        if ((stamp & (0xFFu << kEpochShift)) != epoch_bits) {  // first visit in this call
          const VoxelKey k{kx, ky, kz};
          const uint32_t flags = classes.classify(k);
          const Vec3d c = grid.center_of(k);
          const bool eligible = key_in(k, bmin, bmax) && frustum.contains(c);
          stamp = epoch_bits | (flags & 3u) << kClassShift |
                  ((flags & kNearOccupied) != 0 ? kNear : 0u) | (eligible ? 0u : kDone);
          if (eligible) s.visited.push_back({idx, k});
        }
        const uint32_t cls = stamp >> kClassShift & 3u;
        if ((stamp & kDone) == 0 && !suspect) {
          ++n[cls];
          stamp |= kDone;
        }
        stamps[idx] = stamp;
        if (cls == kOccupied) break;
        if ((stamp & kNear) != 0) suspect = true, fast_mask = kFastMask;
      }
      // Nearest face crossing; ties go to x, then y, then z (as in vsep::traverse).
      if (tz < (ty < tx ? ty : tx)) {
        if (tz > t_end) break;
        kz += sz, idx += iz, tz += dz;
      } else if (ty < tx) {
        if (ty > t_end) break;
        ky += sy, idx += iy, ty += dy;
      } else {
        if (tx > t_end) break;
        kx += sx, idx += ix, tx += dx;
      }
    }
  }
  // Phase 3: the voxels the marches left undecided, by their own line of sight.
  for (const GainScratch::Visited& v : s.visited) {
    uint32_t& stamp = stamps[v.idx];
    if ((stamp & kDone) != 0) continue;
    stamp |= kDone;
    if (line_of_sight_clear(o, grid.center_of(v.key), v.key, inv_r, classes))
      ++n[stamp >> kClassShift & 3u];
  }
  counts.unknown = n[kUnknown];
  counts.free = n[kFree];
  counts.occupied = n[kOccupied];
  return counts;
}

namespace {

/// The dense class bytes, or nullptr when the classes come from the hash map.
inline const uint8_t* dense_classes(const DenseClasses& c) {
  return c.cls.empty() ? nullptr : c.cls.data();
}
inline const uint8_t* dense_classes(const AccessorClasses&) {
  return nullptr;
}

}  // namespace

uint32_t GainEvaluator::Impl::weighted_classes() const {
  const ExplorationWeights& w = config.weights;
  return (w.unmapped != 0.0 ? 1u << kUnknown : 0u) | (w.free != 0.0 ? 1u << kFree : 0u) |
         (w.occupied != 0.0 ? 1u << kOccupied : 0u);
}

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
  auto splat = [&](double fx0, double fx1, double fy0, double fy1, double dist) {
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
  auto inside = [&](int32_t x, int32_t y, int32_t z) {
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

/// The salient points of the grid (occupied, labelled salient), grouped by block.
void collect_salient(const VoxelGrid& grid, SalientIndex& out) {
  out.points.clear();
  out.buckets.clear();
  out.balls.clear();
  GridAccessor acc(grid);
  for (const VoxelKey& m : grid.salient_voxels()) {
    const VoxelBlock* block = acc.block(block_of(m));
    if (block == nullptr) continue;
    const int i = local_index(m);
    if (grid.state_in(*block, i) != VoxelState::kOccupiedSalient)
      continue;  // labelled, not occupied
    out.points.push_back({grid.center_of(m), block->saliency[static_cast<std::size_t>(i)], m});
  }
  // A total order (keys are unique), so the result is deterministic; std::sort does not allocate.
  std::sort(out.points.begin(), out.points.end(), [](const SalientPoint& a, const SalientPoint& b) {
    const BlockKey ba = block_of(a.key), bb = block_of(b.key);
    return ba != bb ? ba < bb : a.key < b.key;
  });
  for (std::size_t j = 0; j < out.points.size();) {
    std::size_t e = j + 1;
    while (e < out.points.size() && block_of(out.points[e].key) == block_of(out.points[j].key))
      ++e;
    Aabb box{out.points[j].centre, out.points[j].centre};
    for (std::size_t q = j; q < e; ++q) {
      box.min = box.min.cwiseMin(out.points[q].centre);
      box.max = box.max.cwiseMax(out.points[q].centre);
    }
    out.buckets.push_back({static_cast<uint32_t>(j), static_cast<uint32_t>(e)});
    out.balls.push_back(box);
    j = e;
  }
}

template <class Classes>
double GainEvaluator::Impl::saliency(const VoxelGrid& grid, Classes& classes, const State4& xi,
                                     const SalientIndex& salient, GainScratch& s) const {
  if (sees_nothing(grid, xi)) return 0.0;
  const Frustum frustum(config.camera, R_B_C, xi);
  const Vec3d& o = xi.position;
  const double range_sq = config.camera.max_range_m * config.camera.max_range_m;
  const double inv_r = grid.inv_resolution();

  // Where the walks read the voxels' classes. On the dense copy, its bytes, by an index
  // stepped along: a walk starts at m, in an allocated block, and stops at its first voxel
  // that is not free, so it never leaves the copy (every free voxel is in an allocated block,
  // and the copy has a voxel of margin around them; a viewpoint outside it is never reached:
  // idx0 = -1). On the hash map, the saliency stamp cube caches its classes: walks
  // towards neighbouring salient voxels cross the same voxels. Stamp: epoch << 2 | class.
  constexpr bool kDense = std::is_same_v<std::remove_const_t<Classes>, DenseClasses>;
  const VoxelKey k0 = grid.key_of(o);
  // A voxel's index in what the walks read: the dense copy, or the stamp cube around k0.
  // (The strides are constants, not an array the index lambda captures: that cost 4 % of the
  // kernel's instructions in reloads.)
  const auto [row, slice] = [&]() -> std::pair<int64_t, int64_t> {
    if constexpr (kDense)
      return {classes.nx, int64_t{classes.nx} * classes.ny};
    else
      return {side, int64_t{side} * side};
  }();
  const int64_t stride[3] = {1, row, slice};
  auto index_of = [&classes, k0, row, slice, h = half](const VoxelKey& k) -> int64_t {
    if constexpr (kDense)
      return static_cast<int64_t>(classes.index(k));
    else
      return (k.z - k0.z + h) * slice + (k.y - k0.y + h) * row + (k.x - k0.x + h);
  };
  bool k0_in = true;  // the viewpoint's voxel is where the walks read
  if constexpr (kDense) k0_in = classes.contains(k0);
  const int64_t idx0 = k0_in ? index_of(k0) : -1;
  uint32_t epoch_bits = 0, free_stamp = 0;
  uint32_t* stamps = nullptr;
  const uint8_t* const dense_cls = dense_classes(classes);
  if constexpr (!kDense) {
    s.next_saliency_epoch(static_cast<std::size_t>(side) * side * side);
    epoch_bits = s.saliency_epoch << 2;
    free_stamp = epoch_bits | kFree;
    stamps = s.saliency_stamps.data();
  }
  // Whether the voxel (kx, ky, kz) at index idx of the walk is free.
  auto is_free = [&](int64_t idx, int32_t kx, int32_t ky, int32_t kz)
      __attribute__((always_inline)) {
    if constexpr (kDense) {
      assert(idx >= 0 &&
             static_cast<std::size_t>(idx) < classes.cls.size() - DenseClasses::kReadPad);
      return (dense_cls[idx] & 3u) == kFree;
    } else {
      assert(idx >= 0 && static_cast<std::size_t>(idx) < s.saliency_stamps.size());
      uint32_t stamp = stamps[idx];
      if (stamp != free_stamp && (stamp & ~3u) != epoch_bits) {  // first visit in this call
        stamp = epoch_bits | classes(VoxelKey{kx, ky, kz});
        stamps[idx] = stamp;
      }
      return stamp == free_stamp;
    }
  };
  const Vec3d sv = o * inv_r;  // the DDA runs in voxel units, as vsep::traverse does
  // Parameters (0 .. 1 along the line of sight) this close count as a tie: far above the
  // rounding of either walk's parameters (~1e-15), so no exact crossing is missed. A false
  // alarm only costs the reference's walk for that line of sight.
  constexpr double kTieEps = 1e-9;

  double gain = 0.0;
  const std::size_t n_buckets = salient.balls.cull(frustum, s.kept);
  for (std::size_t kb = 0; kb < n_buckets; ++kb) {
    const SalientIndex::Bucket& bucket = salient.buckets[s.kept[kb]];
    for (uint32_t q = bucket.begin; q < bucket.end; ++q) {
      const SalientPoint& p = salient.points[q];
      const Vec3d to_m = p.centre - o;
      const double z_sq = to_m.squaredNorm();
      if (z_sq > range_sq || !frustum.contains_offset(to_m, z_sq)) continue;
      // One line of sight o -> centre of m through free voxels only; m itself does not block.
      const int64_t idx_m = index_of(p.key);
      // Walked from m towards the viewpoint: blockers sit mostly next to the target (a
      // surface seen at a slant, unknown space behind it), so blocked walks end early (a third
      // fewer steps on box_room_half). The voxels are those of vsep::traverse from the
      // viewpoint except at exact edge crossings, which hand over to traverse's own walk
      // (below). In voxel units, parameter 0 .. 1.
      const Vec3d cv = p.centre * inv_r;
      const Vec3d d = sv - cv;
      double tx, ty, tz, dx, dy, dz;
      int32_t sx, sy, sz;
      int64_t ix, iy, iz;
      dda_axis(d.x(), 1.0 / d.x(), cv.x(), p.key.x, 1.0, stride[0], tx, dx, sx, ix);
      dda_axis(d.y(), 1.0 / d.y(), cv.y(), p.key.y, 1.0, stride[1], ty, dy, sy, iy);
      dda_axis(d.z(), 1.0 / d.z(), cv.z(), p.key.z, 1.0, stride[2], tz, dz, sz, iz);
      int32_t kx = p.key.x, ky = p.key.y, kz = p.key.z;
      int64_t idx = idx_m;
      // The walk reaches the viewpoint's voxel after |Δk|_1 steps; the budget only guards
      // against rounding.
      int64_t budget =
          std::abs(p.key.x - k0.x) + std::abs(p.key.y - k0.y) + std::abs(p.key.z - k0.z) + 2;
      bool visible = true, tie = false;
      while (idx != idx0) {  // m itself does not block; the viewpoint's voxel is checked
        if (--budget < 0) {
          visible = false;
          break;
        }
        // Two axes crossing at (nearly) the same point: an edge or corner crossed exactly,
        // where the order of the two steps decides which voxel is entered. The reference
        // breaks such ties by its own parameters from o, which this walk from m does not
        // reproduce, so it hands the line of sight to the reference's own walk (viewpoints on
        // the voxel lattice make these common; random viewpoints never come this close).
        // (The axis taken has the least parameter; the next crossing is the least of the
        // other two.)
        if (tz < (ty < tx ? ty : tx)) {
          if (std::min(tx, ty) - tz <= kTieEps) {
            tie = true;
            break;
          }
          kz += sz, idx += iz, tz += dz;
        } else if (ty < tx) {
          if (std::min(tx, tz) - ty <= kTieEps) {
            tie = true;
            break;
          }
          ky += sy, idx += iy, ty += dy;
        } else {
          if (std::min(ty, tz) - tx <= kTieEps) {
            tie = true;
            break;
          }
          kx += sx, idx += ix, tx += dx;
        }
        if (!is_free(idx, kx, ky, kz)) {  // unknown or occupied: blocked
          visible = false;
          break;
        }
      }
      if (tie) {
        if constexpr (std::is_same_v<std::remove_const_t<Classes>, DenseClasses>)
          visible = line_of_sight_clear(o, p.centre, p.key, inv_r, classes, 0.0, kBlocksSaliency);
        else
          visible = line_of_sight_clear(o, p.centre, p.key, inv_r, classes, kBlocksSaliency);
      }
      if (visible)
        gain += saliency_term(p.saliency, z_sq, config.tau, config.fx, config.fy);  // eq. (11)
    }
  }
  return gain;
}

GainEvaluator::GainEvaluator(const GainConfig& config) {
  validate(config);
  impl_ = std::make_unique<Impl>(config);
}

GainEvaluator::~GainEvaluator() = default;
GainEvaluator::GainEvaluator(GainEvaluator&&) noexcept = default;
GainEvaluator& GainEvaluator::operator=(GainEvaluator&&) noexcept = default;

const GainConfig& GainEvaluator::config() const {
  return impl_->config;
}
const RaySet& GainEvaluator::rays() const {
  return impl_->rays;
}

void GainEvaluatorTestAccess::check_every_count(GainEvaluator& evaluator, bool on) {
  evaluator.impl_->check_every_count = on;
}

struct PreparedGrid::Data {
  // The three read the grid only, each into its own part: built side by side (the build is
  // serial work before every batch on a raw grid, and once per plan).
  explicit Data(const VoxelGrid& g) : grid(&g) {
    tbb::parallel_invoke([&] { classes = DenseClasses(g); }, [&] { collect_salient(g, salient); },
                         [&] { occupied.build(g); });
  }
  const VoxelGrid* grid;
  DenseClasses classes;
  SalientIndex salient;
  OccupiedIndex occupied;
};

PreparedGrid::PreparedGrid(const VoxelGrid& grid) : data_(std::make_unique<Data>(grid)) {}
PreparedGrid::~PreparedGrid() = default;
PreparedGrid::PreparedGrid(PreparedGrid&&) noexcept = default;
PreparedGrid& PreparedGrid::operator=(PreparedGrid&&) noexcept = default;
const VoxelGrid& PreparedGrid::grid() const {
  return *data_->grid;
}

ExplorationCounts GainEvaluator::exploration_counts(const VoxelGrid& grid, const State4& xi) const {
  impl_->check(grid);
  AccessorClasses classes(grid);
  GainScratch& s = impl_->scratch.local();
  if (impl_->config.exploration_kernel == ExplorationKernel::kRays)
    return impl_->exploration(grid, classes, xi, s);
  s.occupied.build(grid);
  return impl_->exploration_scan(grid, classes, s.occupied, xi, s, 7u);
}

double GainEvaluator::exploration_gain(const VoxelGrid& grid, const State4& xi) const {
  return exploration_volume(exploration_counts(grid, xi), impl_->config.weights,
                            impl_->config.resolution_m);
}

double GainEvaluator::saliency_gain(const VoxelGrid& grid, const State4& xi) const {
  impl_->check(grid);
  GainScratch& s = impl_->scratch.local();
  collect_salient(grid, s.salient);
  AccessorClasses classes(grid);
  return impl_->saliency(grid, classes, xi, s.salient, s);
}

namespace {

void check_sizes(std::span<const State4> xi, std::span<double> out) {
  if (xi.size() != out.size())
    throw std::invalid_argument("GainEvaluator: " + std::to_string(xi.size()) + " viewpoints but " +
                                std::to_string(out.size()) + " outputs");
}

}  // namespace

void GainEvaluator::exploration_gains(const VoxelGrid& grid, std::span<const State4> xi,
                                      std::span<double> out) const {
  impl_->check(grid);
  check_sizes(xi, out);
  exploration_gains(PreparedGrid(grid), xi, out);
}

void GainEvaluator::saliency_gains(const VoxelGrid& grid, std::span<const State4> xi,
                                   std::span<double> out) const {
  impl_->check(grid);
  check_sizes(xi, out);
  saliency_gains(PreparedGrid(grid), xi, out);
}

void GainEvaluator::exploration_gains(const PreparedGrid& prepared, std::span<const State4> xi,
                                      std::span<double> out) const {
  const VoxelGrid& grid = prepared.grid();
  impl_->check(grid);
  check_sizes(xi, out);
  const Impl& impl = *impl_;
  const DenseClasses& dense = prepared.data_->classes;
  const OccupiedIndex& occupied = prepared.data_->occupied;
  const bool rays = impl.config.exploration_kernel == ExplorationKernel::kRays;
  const uint32_t mask = impl.weighted_classes();  // a class of weight 0 adds nothing
  tbb::parallel_for(
      tbb::blocked_range<std::size_t>(0, xi.size()),
      [&](const tbb::blocked_range<std::size_t>& range) {
        GainScratch& s = impl.scratch.local();
        AccessorClasses hashed(grid);
        for (std::size_t i = range.begin(); i < range.end(); ++i) {
          ExplorationCounts n;
          if (rays)
            n = dense.dense ? impl.exploration(grid, dense, xi[i], s)
                            : impl.exploration(grid, hashed, xi[i], s);
          else
            n = dense.dense ? impl.exploration_scan(grid, dense, occupied, xi[i], s, mask)
                            : impl.exploration_scan(grid, hashed, occupied, xi[i], s, mask);
          out[i] = exploration_volume(n, impl.config.weights, impl.config.resolution_m);
        }
      });
}

void GainEvaluator::saliency_gains(const PreparedGrid& prepared, std::span<const State4> xi,
                                   std::span<double> out) const {
  const VoxelGrid& grid = prepared.grid();
  impl_->check(grid);
  check_sizes(xi, out);
  const Impl& impl = *impl_;
  const DenseClasses& dense = prepared.data_->classes;
  const SalientIndex& salient = prepared.data_->salient;  // shared read-only by the threads
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, xi.size()),
                    [&](const tbb::blocked_range<std::size_t>& range) {
                      GainScratch& s = impl.scratch.local();
                      AccessorClasses hashed(grid);
                      for (std::size_t i = range.begin(); i < range.end(); ++i)
                        out[i] = dense.dense ? impl.saliency(grid, dense, xi[i], salient, s)
                                             : impl.saliency(grid, hashed, xi[i], salient, s);
                    });
}

}  // namespace vsep
