#pragma once
// Internal to the gain kernels (kernels/src/gains/): the classes of voxels (unknown, free,
// occupied, and the near-occupied flag) as the kernels read them, through the grid's hash map
// (AccessorClasses, single calls) or from a dense copy of the grid (DenseClasses, batches).
// The lookups run per voxel inside the kernels' loops: they are defined here, inline, so that
// every kernel's translation unit inlines them (the build has no LTO).

#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <vector>

#include "vsep/kernels/grid_accessor.hpp"
#include "vsep/kernels/voxel_grid.hpp"

namespace vsep {

constexpr uint32_t kUnknown = 0, kFree = 1, kOccupied = 2;  // voxel classes in the stamps
/// Flag next to the class (Classes::classify): an occupied voxel lies in the voxel's 3x3x3
/// neighbourhood (itself included). A ray that has passed such a voxel no longer counts on
/// its own; the voxels it alone reaches are decided by their own line of sight (exploration()).
constexpr uint32_t kNearOccupied = 4;
/// Classes that block a line of sight (bit c for class c): occupied for the exploration gain
/// (NBVP), unknown and occupied for the saliency gain (vsep's choice: the released VSEP
/// implementation treats unknown voxels as transparent).
constexpr uint32_t kBlocksExploration = 1u << kOccupied;
constexpr uint32_t kBlocksSaliency = 1u << kOccupied | 1u << kUnknown;

/// Class of voxel k, read from its block (inlined; GridAccessor::state also derives the
/// saliency label, which the marches do not need).
inline uint32_t voxel_class(GridAccessor& acc, float log_odds_occupied, const VoxelKey& k) {
  const VoxelBlock* b = acc.block(block_of(k));
  if (b == nullptr) return kUnknown;
  const int i = local_index(k);
  if (!b->is_known(i)) return kUnknown;
  return b->log_odds[static_cast<std::size_t>(i)] >= log_odds_occupied ? kOccupied : kFree;
}

/// Voxel classes through the grid's hash map (single calls).
class AccessorClasses {
 public:
  explicit AccessorClasses(const VoxelGrid& grid) : acc_(grid), lo_occ_(grid.log_odds_occupied()) {}
  uint32_t operator()(const VoxelKey& k) { return voxel_class(acc_, lo_occ_, k); }
  /// Class | kNearOccupied (27 lookups; the dense copy stores the flag instead).
  uint32_t classify(const VoxelKey& k) {
    const uint32_t cls = (*this)(k);
    if (cls == kOccupied) return cls | kNearOccupied;
    for (int32_t dz = -1; dz <= 1; ++dz)
      for (int32_t dy = -1; dy <= 1; ++dy)
        for (int32_t dx = -1; dx <= 1; ++dx)
          if ((*this)(VoxelKey{k.x + dx, k.y + dy, k.z + dz}) == kOccupied)
            return cls | kNearOccupied;
    return cls;
  }

 private:
  GridAccessor acc_;
  float lo_occ_;
};

/// Dense voxel classes over the box of allocated blocks (every voxel outside is unknown):
/// one byte per voxel, so a lookup is an index computation instead of a hash probe.
struct DenseClasses {
  /// Larger boxes (maps of hundreds of metres at fine resolution) are not copied; the
  /// kernels then classify through the grid's hash map as the single calls do.
  static constexpr std::size_t kMaxBytes = std::size_t{64} << 20;
  /// Per voxel: class (bits 0-1) | kNearOccupied. The box has one voxel of margin around
  /// the allocated blocks, so that the unknown voxels next to an occupied voxel on a block
  /// of the boundary carry the flag too; every voxel outside the box is unknown, no flag.
  /// After the box, kReadPad bytes (unknown, read by no lookup) keep a load of kReadPad bytes
  /// at any voxel of the box inside the buffer (row_classes).
  std::vector<uint8_t> cls;
  static constexpr std::size_t kReadPad = 16;
  VoxelKey lo{0, 0, 0};
  uint32_t nx = 0, ny = 0, nz = 0;
  bool dense = true;  // false: too large, use AccessorClasses

  DenseClasses() = default;  // no box: every voxel unknown
  explicit DenseClasses(const VoxelGrid& grid) {
    if (grid.num_blocks() == 0) return;
    BlockKey bmin = grid.block_key(0), bmax = bmin;
    grid.for_each_block([&](const BlockKey& b, const VoxelBlock&) {
      bmin = {std::min(bmin.x, b.x), std::min(bmin.y, b.y), std::min(bmin.z, b.z)};
      bmax = {std::max(bmax.x, b.x), std::max(bmax.y, b.y), std::max(bmax.z, b.z)};
    });
    lo = {bmin.x * kBlockSide - 1, bmin.y * kBlockSide - 1, bmin.z * kBlockSide - 1};
    nx = static_cast<uint32_t>((bmax.x - bmin.x + 1) * kBlockSide + 2);
    ny = static_cast<uint32_t>((bmax.y - bmin.y + 1) * kBlockSide + 2);
    nz = static_cast<uint32_t>((bmax.z - bmin.z + 1) * kBlockSide + 2);
    const std::size_t bytes = static_cast<std::size_t>(nx) * ny * nz;
    if (bytes > kMaxBytes) {
      dense = false;
      nx = ny = nz = 0;
      return;
    }
    cls.assign(bytes + kReadPad, static_cast<uint8_t>(kUnknown));
    const float lo_occ = grid.log_odds_occupied();
    std::vector<std::size_t> occupied;
    grid.for_each_block([&](const BlockKey& b, const VoxelBlock& block) {
      // Local index v = x + 8 y + 64 z (voxel_key.hpp): rows of 8 voxels are contiguous in
      // both the block and the dense box.
      const std::size_t base = index(voxel_of(b, 0));
      for (int v = 0; v < kBlockVoxels; ++v) {
        if (!block.is_known(v)) continue;
        const auto x = static_cast<std::size_t>(v & (kBlockSide - 1));
        const auto y = static_cast<std::size_t>((v >> kBlockShift) & (kBlockSide - 1));
        const auto z = static_cast<std::size_t>(v >> (2 * kBlockShift));
        const std::size_t i = base + (z * ny + y) * nx + x;
        const bool occ = block.log_odds[static_cast<std::size_t>(v)] >= lo_occ;
        cls[i] = static_cast<uint8_t>(occ ? kOccupied : kFree);
        if (occ) occupied.push_back(i);
      }
    });
    // Every occupied voxel lies inside the margin, so its 26 neighbours are in the box.
    const std::size_t sy = nx, sz = static_cast<std::size_t>(nx) * ny;
    for (const std::size_t i : occupied)
      for (std::size_t z = i - sz; z <= i + sz; z += sz)
        for (std::size_t y = z - sy; y <= z + sy; y += sy)
          for (std::size_t x = y - 1; x <= y + 1; ++x)
            cls[x] |= static_cast<uint8_t>(kNearOccupied);
  }
  [[nodiscard]] std::size_t index(const VoxelKey& k) const {
    return (static_cast<std::size_t>(k.z - lo.z) * ny + static_cast<std::size_t>(k.y - lo.y)) * nx +
           static_cast<std::size_t>(k.x - lo.x);
  }
  /// The key of the voxel at index i (the inverse of index()).
  [[nodiscard]] VoxelKey key_of(std::size_t i) const {
    const std::size_t row = i / nx;
    return {lo.x + static_cast<int32_t>(i - row * nx), lo.y + static_cast<int32_t>(row % ny),
            lo.z + static_cast<int32_t>(row / ny)};
  }
  [[nodiscard]] bool contains(const VoxelKey& k) const {
    return static_cast<uint32_t>(k.x - lo.x) < nx && static_cast<uint32_t>(k.y - lo.y) < ny &&
           static_cast<uint32_t>(k.z - lo.z) < nz;
  }
  /// Class | kNearOccupied.
  [[nodiscard]] uint32_t classify(const VoxelKey& k) const {
    // Unsigned wrap-around turns the two range tests per axis into one.
    const auto x = static_cast<uint32_t>(k.x - lo.x), y = static_cast<uint32_t>(k.y - lo.y),
               z = static_cast<uint32_t>(k.z - lo.z);
    if (x >= nx || y >= ny || z >= nz) return kUnknown;
    return cls[(static_cast<std::size_t>(z) * ny + y) * nx + x];
  }
  [[nodiscard]] uint32_t operator()(const VoxelKey& k) const { return classify(k) & 3u; }
};

/// The dense class bytes, or nullptr when the classes come from the hash map.
inline const uint8_t* dense_classes(const DenseClasses& c) {
  return c.cls.empty() ? nullptr : c.cls.data();
}
inline const uint8_t* dense_classes(const AccessorClasses&) {
  return nullptr;
}

}  // namespace vsep
