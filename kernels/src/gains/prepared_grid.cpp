// PreparedGrid: the dense class copy, the salient index and the occluder index of a grid, built
// once per planning iteration and read by every batched gain call.

#include <tbb/parallel_invoke.h>

#include <algorithm>
#include <memory>

#include "evaluator_impl.hpp"
#include "vsep/kernels/grid_accessor.hpp"

namespace vsep {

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

// The three read the grid only, each into its own part: built side by side (the build is
// serial work before every batch on a raw grid, and once per plan).
PreparedGrid::Data::Data(const VoxelGrid& g) : grid(&g) {
  tbb::parallel_invoke([&] { classes = DenseClasses(g); }, [&] { collect_salient(g, salient); },
                       [&] { occupied.build(g); });
}

PreparedGrid::PreparedGrid(const VoxelGrid& grid) : data_(std::make_unique<Data>(grid)) {}
PreparedGrid::~PreparedGrid() = default;
PreparedGrid::PreparedGrid(PreparedGrid&&) noexcept = default;
PreparedGrid& PreparedGrid::operator=(PreparedGrid&&) noexcept = default;
const VoxelGrid& PreparedGrid::grid() const {
  return *data_->grid;
}

}  // namespace vsep
