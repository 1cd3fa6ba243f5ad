#pragma once

#include <cassert>
#include <cmath>
#include <cstdlib>
#include <limits>

#include "vsep/kernels/voxel_key.hpp"

namespace vsep {

template <class Visit>
bool traverse(const Vec3d& start, const Vec3d& end, double inv_resolution, Visit&& visit) {
  const Vec3d s = start * inv_resolution;  // in voxel units
  const Vec3d e = end * inv_resolution;
  assert(s.allFinite() && e.allFinite() && s.cwiseAbs().maxCoeff() < 0x1p30 && e.cwiseAbs().maxCoeff() < 0x1p30);
  int32_t key[3] = {static_cast<int32_t>(std::floor(s.x())), static_cast<int32_t>(std::floor(s.y())),
                    static_cast<int32_t>(std::floor(s.z()))};
  const int32_t end_key[3] = {static_cast<int32_t>(std::floor(e.x())), static_cast<int32_t>(std::floor(e.y())),
                              static_cast<int32_t>(std::floor(e.z()))};
  if (!visit(VoxelKey{key[0], key[1], key[2]})) return false;

  const Vec3d d = e - s;
  int32_t step[3];
  double t_max[3];
  double t_delta[3];
  int64_t remaining = 0;  // face crossings left: the L1 distance between the keys
  for (int a = 0; a < 3; ++a) {
    remaining += std::abs(static_cast<int64_t>(end_key[a]) - key[a]);
    if (d[a] > 0.0) {
      step[a] = 1;
      t_delta[a] = 1.0 / d[a];
      t_max[a] = (key[a] + 1.0 - s[a]) * t_delta[a];
    } else if (d[a] < 0.0) {
      step[a] = -1;
      t_delta[a] = -1.0 / d[a];
      t_max[a] = (s[a] - key[a]) * t_delta[a];
    } else {
      step[a] = 0;
      t_delta[a] = std::numeric_limits<double>::infinity();
      t_max[a] = std::numeric_limits<double>::infinity();
    }
  }
  // Each step crosses one face. The crossing count is bounded by the L1 key distance; we
  // also stop on an axis that has already reached its end key, which absorbs the rounding
  // of t_max near the end (the end voxel is then reached through the other axes).
  while (remaining > 0) {
    int a = 0;
    double best = std::numeric_limits<double>::infinity();
    for (int c = 0; c < 3; ++c) {
      if (key[c] != end_key[c] && t_max[c] < best) {
        best = t_max[c];
        a = c;
      }
    }
    if (best == std::numeric_limits<double>::infinity()) break;
    key[a] += step[a];
    t_max[a] += t_delta[a];
    --remaining;
    if (!visit(VoxelKey{key[0], key[1], key[2]})) return false;
  }
  return key[0] == end_key[0] && key[1] == end_key[1] && key[2] == end_key[2];
}

}  // namespace vsep
