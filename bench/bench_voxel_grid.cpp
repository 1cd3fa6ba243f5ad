// Voxel lookup: random keys and keys along rays, through the hash map and the accessor.

#include <benchmark/benchmark.h>

#include <random>

#include "vsep/kernels/dda.hpp"
#include "vsep/kernels/grid_accessor.hpp"
#include "vsep/kernels/voxel_grid.hpp"

namespace vsep {
namespace {

// Frozen input: a 10 x 10 x 3 m volume at r = 0.2 m, every voxel known, every 7th occupied.
// Do not change, or results stop being comparable.
VoxelGrid make_filled_grid() {
  GridConfig c;
  c.resolution_m = 0.2;
  c.bounds = {Vec3d(0, 0, 0), Vec3d(10, 10, 3)};
  VoxelGrid g(c);
  for (int32_t z = 0; z < 15; ++z)
    for (int32_t y = 0; y < 50; ++y)
      for (int32_t x = 0; x < 50; ++x) {
        const VoxelKey k{x, y, z};
        const uint32_t b = g.get_or_allocate(block_of(k));
        const bool hit = (x + 3 * y + 5 * z) % 7 == 0;
        (void)g.update_occupancy(b, local_index(k), hit);
        if (hit) (void)g.update_occupancy(b, local_index(k), hit);
      }
  return g;
}

void BM_VoxelLookup_random(benchmark::State& state) {
  const VoxelGrid g = make_filled_grid();
  std::mt19937 rng(7);
  std::uniform_int_distribution<int32_t> xy(0, 49), z(0, 14);
  std::vector<VoxelKey> keys(4096);
  for (auto& k : keys)
    k = {xy(rng), xy(rng), z(rng)};
  std::size_t occupied = 0;
  for (auto _ : state) {
    for (const auto& k : keys)
      occupied += is_occupied(g.state(k)) ? 1 : 0;
  }
  benchmark::DoNotOptimize(occupied);
  state.SetItemsProcessed(static_cast<int64_t>(state.iterations() * keys.size()));
}
BENCHMARK(BM_VoxelLookup_random)->Name("BM_VoxelLookup/random");

void BM_VoxelLookup_ray(benchmark::State& state) {
  const VoxelGrid g = make_filled_grid();
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> u(0.05, 9.95), w(0.05, 2.95);
  std::vector<std::pair<Vec3d, Vec3d>> rays(256);
  for (auto& r : rays)
    r = {Vec3d(u(rng), u(rng), w(rng)), Vec3d(u(rng), u(rng), w(rng))};
  std::size_t visited = 0, occupied = 0;
  for (auto _ : state) {
    GridAccessor acc(g);
    for (const auto& [a, b] : rays) {
      traverse(a, b, g.inv_resolution(), [&](const VoxelKey& k) {
        ++visited;
        occupied += acc.is_occupied(k) ? 1 : 0;
        return true;
      });
    }
  }
  benchmark::DoNotOptimize(occupied);
  state.SetItemsProcessed(static_cast<int64_t>(visited));
}
BENCHMARK(BM_VoxelLookup_ray)->Name("BM_VoxelLookup/ray_accessor");

// The same rays through VoxelGrid::state() (a hash lookup per voxel): what the accessor saves.
void BM_VoxelLookup_ray_hash(benchmark::State& state) {
  const VoxelGrid g = make_filled_grid();
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> u(0.05, 9.95), w(0.05, 2.95);
  std::vector<std::pair<Vec3d, Vec3d>> rays(256);
  for (auto& r : rays)
    r = {Vec3d(u(rng), u(rng), w(rng)), Vec3d(u(rng), u(rng), w(rng))};
  std::size_t visited = 0, occupied = 0;
  for (auto _ : state) {
    for (const auto& [a, b] : rays) {
      traverse(a, b, g.inv_resolution(), [&](const VoxelKey& k) {
        ++visited;
        occupied += is_occupied(g.state(k)) ? 1 : 0;
        return true;
      });
    }
  }
  benchmark::DoNotOptimize(occupied);
  state.SetItemsProcessed(static_cast<int64_t>(visited));
}
BENCHMARK(BM_VoxelLookup_ray_hash)->Name("BM_VoxelLookup/ray_hash");

}  // namespace
}  // namespace vsep
