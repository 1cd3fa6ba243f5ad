#include "support/gain_reference.hpp"

#include <algorithm>
#include <cmath>

#include "vsep/kernels/dda.hpp"
#include "vsep/kernels/grid_accessor.hpp"

namespace vsep::test {
namespace {

/// Keys whose centres lie in `box`, intersected with [kmin, kmax]; false when empty.
bool key_range(const VoxelGrid& grid, const Aabb& box, VoxelKey kmin, VoxelKey kmax, VoxelKey& lo,
               VoxelKey& hi) {
  const double r = grid.resolution();
  for (int a = 0; a < 3; ++a) {
    // centre (k + 0.5) r in [min, max]
    const auto k0 = static_cast<int32_t>(std::ceil(box.min[a] / r - 0.5));
    const auto k1 = static_cast<int32_t>(std::floor(box.max[a] / r - 0.5));
    (&lo.x)[a] = std::max(k0, (&kmin.x)[a]);
    (&hi.x)[a] = std::min(k1, (&kmax.x)[a]);
    if ((&lo.x)[a] > (&hi.x)[a]) return false;
  }
  return true;
}

/// Calls f(key, centre) for every voxel of the key box whose centre is in the frustum.
template <class F>
void for_each_voxel_in_frustum(const VoxelGrid& grid, const Frustum& frustum, VoxelKey kmin,
                               VoxelKey kmax, F&& f) {
  VoxelKey lo, hi;
  if (!key_range(grid, frustum.bounding_box(), kmin, kmax, lo, hi)) return;
  for (int32_t z = lo.z; z <= hi.z; ++z)
    for (int32_t y = lo.y; y <= hi.y; ++y)
      for (int32_t x = lo.x; x <= hi.x; ++x) {
        const VoxelKey k{x, y, z};
        const Vec3d c = grid.center_of(k);
        if (frustum.contains(c)) f(k, c);
      }
}

bool finite(const State4& xi) {
  return xi.position.allFinite() && std::isfinite(xi.yaw_rad);
}

}  // namespace

ExplorationCounts reference_exploration_counts(const VoxelGrid& grid, const GainConfig& config,
                                               const State4& xi) {
  ExplorationCounts n;
  if (!finite(xi)) return n;
  const Frustum frustum(config.camera, xi);
  GridAccessor target(grid), walk(grid);
  for_each_voxel_in_frustum(grid, frustum, grid.bounds_min_key(), grid.bounds_max_key(),
                            [&](const VoxelKey& k, const Vec3d& c) {
                              bool blocked = false;
                              traverse(xi.position, c, grid.inv_resolution(),
                                       [&](const VoxelKey& v) {
                                         if (v == k) return false;
                                         blocked = walk.is_occupied(v);
                                         return !blocked;
                                       });
                              if (blocked) return;
                              const VoxelState s = target.state(k);
                              if (is_occupied(s))
                                ++n.occupied;
                              else if (s == VoxelState::kFree)
                                ++n.free;
                              else
                                ++n.unknown;
                            });
  return n;
}

double reference_exploration_gain(const VoxelGrid& grid, const GainConfig& config,
                                  const State4& xi) {
  return exploration_volume(reference_exploration_counts(grid, config, xi), config.weights,
                            grid.resolution());
}

double reference_saliency_gain(const VoxelGrid& grid, const GainConfig& config, const State4& xi) {
  if (!finite(xi)) return 0.0;
  const Frustum frustum(config.camera, xi);
  GridAccessor target(grid), walk(grid);
  double gain = 0.0;
  for_each_voxel_in_frustum(
      grid, frustum, grid.extent_min_key(), grid.extent_max_key(),
      [&](const VoxelKey& k, const Vec3d& c) {
        const VoxelBlock* b = target.block(block_of(k));
        if (b == nullptr) return;
        const int i = local_index(k);
        if (grid.state_in(*b, i) != VoxelState::kOccupiedSalient) return;
        bool visible = false;
        traverse(xi.position, c, grid.inv_resolution(), [&](const VoxelKey& v) {
          if (v == k) {
            visible = true;
            return false;
          }
          return walk.state(v) == VoxelState::kFree;
        });
        if (visible)
          gain += saliency_term(b->saliency[static_cast<std::size_t>(i)],
                                (c - xi.position).squaredNorm(), config.tau, config.fx, config.fy);
      });
  return gain;
}

}  // namespace vsep::test
