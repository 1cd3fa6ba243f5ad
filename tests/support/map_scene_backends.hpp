#pragma once
// The MapScene representations the tests and benchmarks compare (bench/README.md, "Map
// scene"): the production voxel boxes, and three alternatives kept here, out of the library,
// because only measurements and oracle tests use them.
//   kVoxelBoxes  one Embree user box per occupied voxel (kernels; what MapScene makes)
//   kBlockMasks  one user primitive per block, a DDA over its 8^3 occupancy bit mask
//   kBrickMasks  the same per 4^3 brick (one 64-bit word)
//   kBlockQuads  the exposed faces of the occupied voxels, one quad mesh per block

#include <cstdint>
#include <memory>

#include "vsep/kernels/map_scene.hpp"

struct RTCDeviceTy;

namespace vsep {

enum class MapSceneRepresentation : uint8_t {
  kVoxelBoxes = 0,
  kBlockMasks,
  kBrickMasks,
  kBlockQuads
};
[[nodiscard]] const char* to_string(MapSceneRepresentation r);

/// A MapScene of representation `r`. `cull_faces_across_blocks` (kBlockQuads only): cull the
/// faces between occupied voxels of neighbouring blocks, so that a block whose boundary layer
/// changed also rebuilds the neighbour across it; off: boundary faces are always emitted.
[[nodiscard]] MapScene make_map_scene(MapSceneRepresentation r, const MapSceneConfig& config = {},
                                      bool cull_faces_across_blocks = true);

namespace detail {
class SceneBackend;
[[nodiscard]] std::unique_ptr<SceneBackend> make_block_masks(RTCDeviceTy* device, bool fast_build);
[[nodiscard]] std::unique_ptr<SceneBackend> make_brick_masks(RTCDeviceTy* device, bool fast_build);
[[nodiscard]] std::unique_ptr<SceneBackend> make_block_quads(RTCDeviceTy* device,
                                                             bool cull_across_blocks,
                                                             bool fast_build);
}  // namespace detail

}  // namespace vsep
