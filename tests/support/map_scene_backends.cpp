#include "support/map_scene_backends.hpp"

#include "vsep/kernels/detail/map_scene_backend.hpp"

namespace vsep {

const char* to_string(MapSceneRepresentation r) {
  switch (r) {
    case MapSceneRepresentation::kBlockMasks:
      return "block_masks";
    case MapSceneRepresentation::kBrickMasks:
      return "brick_masks";
    case MapSceneRepresentation::kBlockQuads:
      return "block_quads";
    case MapSceneRepresentation::kVoxelBoxes:
      return "voxel_boxes";
  }
  return "?";
}

MapScene make_map_scene(MapSceneRepresentation r, const MapSceneConfig& config, bool cull) {
  switch (r) {
    case MapSceneRepresentation::kBlockMasks:
      return MapScene(config, detail::make_block_masks);
    case MapSceneRepresentation::kBrickMasks:
      return MapScene(config, detail::make_brick_masks);
    case MapSceneRepresentation::kBlockQuads:
      return MapScene(config, [cull](RTCDeviceTy* device, bool fast_build) {
        return detail::make_block_quads(device, cull, fast_build);
      });
    case MapSceneRepresentation::kVoxelBoxes:
      break;
  }
  return MapScene(config);
}

}  // namespace vsep
