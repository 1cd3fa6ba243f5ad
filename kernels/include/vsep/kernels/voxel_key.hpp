#pragma once
// Integer voxel and block coordinates of the flat hashed grid.
//
// A voxel key k covers the cube [k r, (k + 1) r) per axis, so voxel boundaries lie on
// multiples of the resolution r (the same alignment as OctoMap's keys). Blocks group
// 8 x 8 x 8 voxels: block = floor(k / 8), local index = (k mod 8) with x fastest.

#include <cmath>
#include <cstddef>
#include <cstdint>
#include <functional>

#include "vsep/kernels/geometry.hpp"

namespace vsep {

inline constexpr int kBlockShift = 3;
inline constexpr int kBlockSide = 1 << kBlockShift;  // 8
inline constexpr int kBlockMask = kBlockSide - 1;
inline constexpr int kBlockVoxels = kBlockSide * kBlockSide * kBlockSide;  // 512

struct VoxelKey {
  int32_t x = 0;
  int32_t y = 0;
  int32_t z = 0;
  friend constexpr bool operator==(const VoxelKey&, const VoxelKey&) = default;
  friend constexpr auto operator<=>(const VoxelKey& a, const VoxelKey& b) {
    if (a.z != b.z) return a.z <=> b.z;
    if (a.y != b.y) return a.y <=> b.y;
    return a.x <=> b.x;
  }
};

struct BlockKey {
  int32_t x = 0;
  int32_t y = 0;
  int32_t z = 0;
  friend constexpr bool operator==(const BlockKey&, const BlockKey&) = default;
  friend constexpr auto operator<=>(const BlockKey& a, const BlockKey& b) {
    if (a.z != b.z) return a.z <=> b.z;
    if (a.y != b.y) return a.y <=> b.y;
    return a.x <=> b.x;
  }
};

/// Spatial hash (the three large primes of Teschner et al. 2003).
struct KeyHash {
  [[nodiscard]] std::size_t operator()(const VoxelKey& k) const noexcept { return mix(k.x, k.y, k.z); }
  [[nodiscard]] std::size_t operator()(const BlockKey& k) const noexcept { return mix(k.x, k.y, k.z); }
  [[nodiscard]] static std::size_t mix(int32_t x, int32_t y, int32_t z) noexcept {
    const auto ux = static_cast<uint64_t>(static_cast<uint32_t>(x));
    const auto uy = static_cast<uint64_t>(static_cast<uint32_t>(y));
    const auto uz = static_cast<uint64_t>(static_cast<uint32_t>(z));
    uint64_t h = (ux * 73856093ULL) ^ (uy * 19349663ULL) ^ (uz * 83492791ULL);
    h ^= h >> 29;  // robin_map masks the low bits; fold the high ones in
    return static_cast<std::size_t>(h);
  }
};

[[nodiscard]] constexpr BlockKey block_of(const VoxelKey& k) {
  // Arithmetic right shift is floor division by 8, also for negative keys (C++20).
  return {k.x >> kBlockShift, k.y >> kBlockShift, k.z >> kBlockShift};
}

[[nodiscard]] constexpr int local_index(const VoxelKey& k) {
  return (k.x & kBlockMask) | ((k.y & kBlockMask) << kBlockShift) |
         ((k.z & kBlockMask) << (2 * kBlockShift));
}

[[nodiscard]] constexpr VoxelKey voxel_of(const BlockKey& b, int local) {
  return {(b.x << kBlockShift) | (local & kBlockMask),
          (b.y << kBlockShift) | ((local >> kBlockShift) & kBlockMask),
          (b.z << kBlockShift) | ((local >> (2 * kBlockShift)) & kBlockMask)};
}

/// Key of the voxel containing point p at resolution r (given as 1/r).
[[nodiscard]] inline VoxelKey key_of(const Vec3d& p, double inv_resolution) {
  return {static_cast<int32_t>(std::floor(p.x() * inv_resolution)),
          static_cast<int32_t>(std::floor(p.y() * inv_resolution)),
          static_cast<int32_t>(std::floor(p.z() * inv_resolution))};
}

[[nodiscard]] inline Vec3d center_of(const VoxelKey& k, double resolution) {
  return {(k.x + 0.5) * resolution, (k.y + 0.5) * resolution, (k.z + 0.5) * resolution};
}

}  // namespace vsep
