#include "support/reference_integration.hpp"

#include <map>
#include <set>

#include "vsep/kernels/dda.hpp"

namespace vsep::test {

void reference_integrate_points(VoxelGrid& grid, std::span<const Vec3d> points_W, const Vec3d& o,
                                const IntegrationConfig& config) {
  const double r = grid.resolution(), hair = 1e-6 * r;
  const VoxelKey klo = grid.extent_min_key(), khi = grid.extent_max_key();
  const Vec3d lo(klo.x * r + hair, klo.y * r + hair, klo.z * r + hair);
  const Vec3d hi((khi.x + 1) * r - hair, (khi.y + 1) * r - hair, (khi.z + 1) * r - hair);
  std::map<VoxelKey, bool> marks;  // true: occupied
  for (const Vec3d& p : points_W) {
    if (!p.allFinite()) continue;
    Vec3d d = p - o;
    const double len = d.stableNorm();
    if (len == 0.0 || len < config.min_range_m) continue;
    const bool range_cut = len > config.max_range_m;
    if (range_cut) d *= config.max_range_m / len;
    double t0 = 0.0, t1 = 1.0;
    bool hit = true;
    for (int a = 0; a < 3 && hit; ++a) {
      if (d[a] == 0.0) {
        hit = o[a] >= lo[a] && o[a] <= hi[a];
        continue;
      }
      double ta = (lo[a] - o[a]) / d[a], tb = (hi[a] - o[a]) / d[a];
      if (ta > tb) std::swap(ta, tb);
      t0 = std::max(t0, ta);
      t1 = std::min(t1, tb);
      hit = t0 <= t1;
    }
    if (!hit) continue;
    const bool end_cut = t1 < 1.0;
    const Vec3d a = o + t0 * d, b = end_cut ? Vec3d(o + t1 * d) : Vec3d(o + d);
    const VoxelKey end = grid.key_of(b);
    traverse(a, b, grid.inv_resolution(), [&](const VoxelKey& k) {
      if (k == end) {
        if (end_cut)
          marks.try_emplace(k, false);
        else if (!range_cut)
          marks[k] = true;
      } else {
        marks.try_emplace(k, false);
      }
      return true;
    });
  }
  for (const auto& [k, occupied] : marks) {
    const uint32_t b = grid.get_or_allocate(block_of(k));
    (void)grid.update_occupancy(b, local_index(k), occupied);
  }
}

VoxelDiff diff_maps(const VoxelGrid& a, const VoxelGrid& b) {
  std::set<VoxelKey> keys;
  a.for_each_known_voxel([&](const VoxelKey& k, VoxelState) { keys.insert(k); });
  b.for_each_known_voxel([&](const VoxelKey& k, VoxelState) { keys.insert(k); });
  VoxelDiff d;
  for (const VoxelKey& k : keys) {
    ++d.compared;
    if (a.probability(k) != b.probability(k)) ++d.differ;
  }
  return d;
}

}  // namespace vsep::test
