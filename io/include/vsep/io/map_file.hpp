#pragma once
// The vsep map file (.vsepmap): the whole voxel grid, lossless, versioned.
//
// Layout (little-endian), version 1:
//   offset 0   char[8]  magic "VSEPMAP\0"
//          8   u32      format version (1)
//         12   u32      header size in bytes (128, from offset 0, includes these fields)
//         16   f64      resolution r
//         24   f64[6]   bounds min xyz, max xyz
//         72   f64      margin
//         80   f32[5]   occupancy: prob_hit, prob_miss, clamp_min, clamp_max, threshold
//        100   u32      reserved (0)
//        104   u64      max_memory_bytes
//        112   u64      block count N
//        120   u64      checksum of bytes [0, 120)
//        128   blocks, N times, sorted by block key (z, y, x), 7764 bytes each:
//                 i32[3] block key, u64[8] known bits, f32[512] log-odds, f32[512] saliency,
//                 u8[512] saliency state, f32[512] salient-since, u16[512] observations,
//                 u64 checksum of the block's preceding 7756 bytes
//   file size = 128 + 7764 N exactly.
// Checksum: FNV-1a 64 over the bytes read as little-endian u64 words (offset basis
// 14695981039346656037, prime 1099511628211; h = (h ^ word) * prime), then over the 0-7
// remaining bytes one at a time. A single changed word is always detected, and the per-block
// checksums let an error name where the damage is.
//
// save_map() writes to a temporary file in the same directory, fsyncs it and renames it over
// the target, so an interrupted or failed save never leaves a torn file: the target holds
// the old map or the new one. load_map() / decode_map() throw MapFileError naming the file,
// the problem and the byte offset. Lossless: decode_map(encode_map(g)) re-encodes to the same
// bytes; block indices and the order of salient_voxels() are those of key order after a load.
// Thread safety: the functions share no state.

#include <cstdint>
#include <filesystem>
#include <span>
#include <stdexcept>
#include <string>
#include <vector>

#include "vsep/kernels/voxel_grid.hpp"

namespace vsep::io {

inline constexpr uint32_t kMapFormatVersion = 1;

class MapFileError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

void save_map(const VoxelGrid& grid, const std::filesystem::path& path);
[[nodiscard]] VoxelGrid load_map(const std::filesystem::path& path);

/// Checksum used by the format (see above), exposed for tools and tests.
[[nodiscard]] uint64_t map_checksum(std::span<const uint8_t> bytes);

/// Serialised bytes of a grid (what save_map writes).
[[nodiscard]] std::vector<uint8_t> encode_map(const VoxelGrid& grid);
/// Parses bytes produced by encode_map; `name` is used in error messages.
[[nodiscard]] VoxelGrid decode_map(std::span<const uint8_t> bytes, const std::string& name);

}  // namespace vsep::io
