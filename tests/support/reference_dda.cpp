#include "support/reference_dda.hpp"

#include <algorithm>
#include <cmath>

namespace vsep::test {

std::vector<CrossedVoxel> crossed_voxels_reference(const Vec3d& a, const Vec3d& b, double r) {
  std::vector<CrossedVoxel> out;
  const VoxelKey ka = key_of(a, 1.0 / r), kb = key_of(b, 1.0 / r);
  const VoxelKey lo{std::min(ka.x, kb.x) - 1, std::min(ka.y, kb.y) - 1, std::min(ka.z, kb.z) - 1};
  const VoxelKey hi{std::max(ka.x, kb.x) + 1, std::max(ka.y, kb.y) + 1, std::max(ka.z, kb.z) + 1};
  const Vec3d d = b - a;
  for (int32_t z = lo.z; z <= hi.z; ++z)
    for (int32_t y = lo.y; y <= hi.y; ++y)
      for (int32_t x = lo.x; x <= hi.x; ++x) {
        const int32_t k[3] = {x, y, z};
        double t0 = 0.0, t1 = 1.0;
        bool hit = true, half_open = true;
        for (int ax = 0; ax < 3 && hit; ++ax) {
          const double c0 = k[ax] * r, c1 = (k[ax] + 1) * r;
          if (d[ax] == 0.0) {
            hit = a[ax] >= c0 && a[ax] <= c1;
            half_open = half_open && a[ax] < c1;
            continue;
          }
          double ta = (c0 - a[ax]) / d[ax], tb = (c1 - a[ax]) / d[ax];
          if (ta > tb) std::swap(ta, tb);
          t0 = std::max(t0, ta);
          t1 = std::min(t1, tb);
          hit = t0 <= t1;
        }
        if (hit) out.push_back({VoxelKey{x, y, z}, t0, t1, half_open});
      }
  std::sort(out.begin(), out.end(),
            [](const CrossedVoxel& p, const CrossedVoxel& q) { return p.t_enter < q.t_enter; });
  return out;
}

}  // namespace vsep::test
