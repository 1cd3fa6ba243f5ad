#pragma once
// Read accessor that caches the last block it found, so that consecutive lookups along a
// ray skip the hash map (7 of 8 steps of a DDA stay in the same block on average).
//
// Validity: the cached block pointer stays valid while blocks are added (they never move).
// A cached miss ("no block here") is re-checked once the grid has allocated more blocks.
// clear(), copy or move assignment to the grid and moving from it replace its storage; these
// are detected through VoxelGrid::generation() and the cache is refreshed. Destroying the
// grid while an accessor refers to it is a lifetime bug the accessor cannot detect.
// One accessor per thread (it is not thread-safe itself); it is cheap to construct.

#include "vsep/kernels/voxel_grid.hpp"

namespace vsep {

class GridAccessor {
 public:
  explicit GridAccessor(const VoxelGrid& grid) : grid_(&grid) {}

  [[nodiscard]] const VoxelGrid& grid() const { return *grid_; }

  [[nodiscard]] const VoxelBlock* block(const BlockKey& b) {
    if (b == key_ && generation_ == grid_->generation() &&
        (block_ != nullptr || blocks_seen_ == grid_->num_blocks()))
      return block_;
    key_ = b;
    generation_ = grid_->generation();
    blocks_seen_ = grid_->num_blocks();
    block_ = grid_->find_block(b);
    return block_;
  }

  [[nodiscard]] VoxelState state(const VoxelKey& k) {
    const VoxelBlock* b = block(block_of(k));
    return b == nullptr ? VoxelState::kUnknown : grid_->state_in(*b, local_index(k));
  }

  [[nodiscard]] bool is_occupied(const VoxelKey& k) {
    const VoxelBlock* b = block(block_of(k));
    if (b == nullptr) return false;
    const int i = local_index(k);
    return b->is_known(i) && b->log_odds[i] >= grid_->log_odds_occupied();
  }

 private:
  const VoxelGrid* grid_;
  BlockKey key_{INT32_MIN, INT32_MIN, INT32_MIN};
  const VoxelBlock* block_ = nullptr;
  std::size_t blocks_seen_ = 0;
  uint64_t generation_ = ~uint64_t{0};
};

}  // namespace vsep
