#pragma once
// Internal to the gain kernels (kernels/src/gains/): the line-of-sight walks (the definition's
// own test, vsep::traverse's voxels) and the small per-axis helpers of the kernels' DDA loops.
// They sit in an anonymous namespace, as they did when the kernels were one file: every
// kernel's translation unit has its own copy, inlined or not as in that file (the build has no
// LTO; where the smaller units changed GCC's choice, a noinline restores it: evaluator_impl.hpp,
// "Inlining"). [[maybe_unused]] only because not every kernel calls every overload.

#ifdef __SSE2__
#include <emmintrin.h>
#endif

#include <algorithm>
#include <cstdint>
#include <cstdlib>
#include <limits>

#include "classes.hpp"
#include "vsep/kernels/dda.hpp"
#include "vsep/kernels/detail/int_floor.hpp"

namespace vsep {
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
/// Out of line as in gains.cpp (evaluator_impl.hpp, "Inlining").
[[maybe_unused, gnu::noinline]] bool line_of_sight_clear(const WalkStart& from, const Vec3d& c,
                                                         const VoxelKey& k, double inv_r,
                                                         const DenseClasses& classes,
                                                         double t_skip = 0.0,
                                                         uint32_t blocking = kBlocksExploration,
                                                         VoxelKey* blocker = nullptr) {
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
[[maybe_unused]] bool line_of_sight_clear(const Vec3d& o, const Vec3d& c, const VoxelKey& k,
                                          double inv_r, const DenseClasses& classes,
                                          double t_skip = 0.0,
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

}  // namespace vsep
