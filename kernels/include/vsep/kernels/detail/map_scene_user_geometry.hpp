#pragma once
// Internal to MapScene's user-geometry backends (kernels' voxel boxes, and the alternatives
// the tests and benchmarks compare in tests/support/map_scene_backends.hpp): the ray in
// double precision, the slab test, the tie rule and the hit write-back. Not an API.

#include <embree3/rtcore.h>

#include <algorithm>
#include <limits>

#include "vsep/kernels/voxel_key.hpp"

namespace vsep::detail {

inline constexpr double kInf = std::numeric_limits<double>::infinity();
// User bounds are padded outward so that single-precision rounding never culls a ray the
// double-precision test would hit.
inline constexpr double kBoundsPadFraction = 1e-4;

struct RayD {
  double o[3];
  double d[3];
  double tnear;
  double tfar;
};

inline RayD load_ray(RTCRayN* ray, unsigned N, unsigned i) {
  return {{RTCRayN_org_x(ray, N, i), RTCRayN_org_y(ray, N, i), RTCRayN_org_z(ray, N, i)},
          {RTCRayN_dir_x(ray, N, i), RTCRayN_dir_y(ray, N, i), RTCRayN_dir_z(ray, N, i)},
          RTCRayN_tnear(ray, N, i),
          RTCRayN_tfar(ray, N, i)};
}

/// Entry distance of the ray into the box [lo, hi] (world, metres) clipped to [t0, t1],
/// or +inf when it misses. Rays starting inside report t0.
inline double box_entry(const RayD& r, const double lo[3], const double hi[3], double t0,
                        double t1) {
  for (int a = 0; a < 3; ++a) {
    if (r.d[a] == 0.0) {
      if (r.o[a] < lo[a] || r.o[a] > hi[a]) return kInf;
      continue;
    }
    const double inv = 1.0 / r.d[a];
    double ta = (lo[a] - r.o[a]) * inv, tb = (hi[a] - r.o[a]) * inv;
    if (ta > tb) std::swap(ta, tb);
    t0 = std::max(t0, ta);
    t1 = std::min(t1, tb);
    if (t0 > t1) return kInf;
  }
  return t0;
}

/// Accepts a candidate hit at distance t on voxel `key` when it is nearer than the current
/// hit, or equally near with a smaller key. `current` decodes the current hit's key.
template <class Current>
bool better(float t, const VoxelKey& key, float tfar, unsigned current_geom, Current&& current) {
  if (t < tfar) return true;
  if (t > tfar) return false;
  if (current_geom == RTC_INVALID_GEOMETRY_ID) return true;  // t == t_max: inclusive
  return key < current();
}

inline void write_hit(RTCRayHitN* rh, unsigned N, unsigned i, float t, unsigned geomID,
                      unsigned primID, float u, const RTCIntersectContext* ctx) {
  RTCRayN* ray = RTCRayHitN_RayN(rh, N);
  RTCHitN* hit = RTCRayHitN_HitN(rh, N);
  RTCRayN_tfar(ray, N, i) = t;
  RTCHitN_Ng_x(hit, N, i) = -RTCRayN_dir_x(ray, N, i);
  RTCHitN_Ng_y(hit, N, i) = -RTCRayN_dir_y(ray, N, i);
  RTCHitN_Ng_z(hit, N, i) = -RTCRayN_dir_z(ray, N, i);
  RTCHitN_u(hit, N, i) = u;
  RTCHitN_v(hit, N, i) = 0.0f;
  RTCHitN_primID(hit, N, i) = primID;
  RTCHitN_geomID(hit, N, i) = geomID;
  RTCHitN_instID(hit, N, i, 0) = ctx->instID[0];
}

}  // namespace vsep::detail
