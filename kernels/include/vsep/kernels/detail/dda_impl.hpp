#pragma once

#include <cassert>
#include <cmath>
#include <cstdlib>
#include <limits>

#include "vsep/kernels/detail/int_floor.hpp"
#include "vsep/kernels/voxel_key.hpp"

namespace vsep {
namespace detail {

/// The half of a walk's set-up that depends only on its start point, for many walks from
/// one point (the gain kernels' lines of sight from a viewpoint): the start in voxel units,
/// its voxel, and the numerators of the first crossing parameters.
struct DdaStart {
  double s[3];     // the start in voxel units
  int32_t key[3];  // its voxel
  double up[3];    // key + 1 - s: towards a positive direction
  double down[3];  // s - key: towards a negative direction

  [[gnu::always_inline]] DdaStart(const Vec3d& start, double inv_resolution) {
    const Vec3d sv = start * inv_resolution;  // in voxel units
    assert(sv.allFinite() && sv.cwiseAbs().maxCoeff() < 0x1p30);
    for (int a = 0; a < 3; ++a) {
      s[a] = sv[a];
      key[a] = floor_to_int(s[a]);  // std::floor's integer for the asserted |s| < 2^30
      up[a] = key[a] + 1.0 - s[a];
      down[a] = s[a] - key[a];
    }
  }
};

/// State of one Amanatides-Woo walk in voxel units. Shared by traverse() and the depth
/// integration kernel, so both visit exactly the same voxels.
struct DdaWalk {
  int32_t key[3];
  int32_t end_key[3];
  int32_t step[3];
  double t_max[3];    // segment parameter of the next face crossing per axis (inf: axis done)
  double t_delta[3];  // parameter advance per voxel per axis
  int64_t remaining;  // face crossings left: the L1 distance between the keys

  // Always inlined: its callers set up one walk per voxel (the gain kernels' lines of sight),
  // where GCC 12 left it an out-of-line call (inlining saves 3.6 % of the exploration kernel's
  // instructions under callgrind, BM_ExplorationGain/vsep).
  [[gnu::always_inline]] DdaWalk(const Vec3d& start, const Vec3d& end, double inv_resolution)
      : DdaWalk(DdaStart(start, inv_resolution), end, inv_resolution) {}

  /// The same walk from a start set up once: the same arithmetic, so the same voxels.
  [[gnu::always_inline]] DdaWalk(const DdaStart& from, const Vec3d& end, double inv_resolution) {
    const Vec3d e = end * inv_resolution;  // in voxel units
    assert(e.allFinite() && e.cwiseAbs().maxCoeff() < 0x1p30);
    constexpr double kInf = std::numeric_limits<double>::infinity();
    remaining = 0;
    for (int a = 0; a < 3; ++a) {
      key[a] = from.key[a];
      end_key[a] = floor_to_int(e[a]);
      remaining += std::abs(static_cast<int64_t>(end_key[a]) - key[a]);
      const double d = e[a] - from.s[a];
      if (d > 0.0) {
        step[a] = 1;
        t_delta[a] = 1.0 / d;
        t_max[a] = from.up[a] * t_delta[a];
      } else if (d < 0.0) {
        step[a] = -1;
        t_delta[a] = -1.0 / d;
        t_max[a] = from.down[a] * t_delta[a];
      } else {
        step[a] = 0;
        t_delta[a] = kInf;
        t_max[a] = kInf;
      }
      // A straight segment crosses exactly |end_key - key| faces per axis. An axis that has
      // reached its end key takes no further steps; this absorbs the rounding of t_max near
      // the end (the end voxel is then reached through the other axes).
      if (key[a] == end_key[a]) t_max[a] = kInf;
    }
  }

  /// Steps into the next voxel (requires remaining > 0) and returns the axis it crossed.
  /// Ties (edges, corners) go to x before y before z: the first minimal t_max.
  int advance() {
    const int a =
        t_max[0] <= t_max[1] ? (t_max[0] <= t_max[2] ? 0 : 2) : (t_max[1] <= t_max[2] ? 1 : 2);
    key[a] += step[a];
    t_max[a] =
        key[a] == end_key[a] ? std::numeric_limits<double>::infinity() : t_max[a] + t_delta[a];
    --remaining;
    return a;
  }

  [[nodiscard]] VoxelKey current() const { return {key[0], key[1], key[2]}; }
};

}  // namespace detail

template <class Visit>
bool traverse(const Vec3d& start, const Vec3d& end, double inv_resolution, Visit&& visit) {
  detail::DdaWalk w(start, end, inv_resolution);
  if (!visit(w.current())) return false;
  while (w.remaining > 0) {
    (void)w.advance();
    if (!visit(w.current())) return false;
  }
  return true;
}

}  // namespace vsep
