#pragma once
// The geometry backend behind MapScene: the interface, and the production one (voxel boxes).
// A detail header: for MapScene's own sources and for the alternative backends that the
// tests and benchmarks compare with it (tests/support/map_scene_backends.hpp). Not an API.

#include <embree3/rtcore.h>

#include <array>
#include <memory>
#include <span>
#include <vector>

#include "vsep/kernels/map_scene.hpp"

namespace vsep::detail {

/// Occupied voxels of one block: word z, bit (x + 8 y), i.e. bit local_index & 63 of word
/// local_index >> 6.
using OccMask = std::array<uint64_t, kBlockSide>;

[[nodiscard]] inline bool mask_empty(const OccMask& m) {
  uint64_t any = 0;
  for (const uint64_t w : m)
    any |= w;
  return any == 0;
}
[[nodiscard]] inline bool mask_test(const OccMask& m, int x, int y, int z) {
  return (m[static_cast<std::size_t>(z)] >> (x + kBlockSide * y)) & 1u;
}
[[nodiscard]] inline bool mask_test(const OccMask& m, int local) {
  return (m[static_cast<std::size_t>(local >> 6)] >> (local & 63)) & 1u;
}
[[nodiscard]] OccMask occupancy_mask(const VoxelGrid& grid, const VoxelBlock& block);

/// Custom deleters so Embree handles are owned by std::unique_ptr.
struct SceneRelease {
  void operator()(RTCScene s) const { rtcReleaseScene(s); }
};
struct GeometryRelease {
  void operator()(RTCGeometry g) const { rtcReleaseGeometry(g); }
};
using SceneHandle = std::unique_ptr<RTCSceneTy, SceneRelease>;
using GeometryHandle = std::unique_ptr<RTCGeometryTy, GeometryRelease>;

/// What the backends share: one slot per grid block index.
struct SlotTable {
  double resolution = 0.0;
  std::vector<BlockKey> keys;
  std::vector<OccMask> masks;
};

class SceneBackend {
 public:
  virtual ~SceneBackend() = default;
  /// The top-level scene that queries trace.
  [[nodiscard]] virtual RTCScene scene() const = 0;
  /// The table grew to `slots` entries (new ones empty).
  virtual void resize(std::size_t slots) = 0;
  /// Regenerates the geometry of `slots` (ascending, unique) from the table's masks; the
  /// grid is given for neighbour lookups.
  virtual void rebuild(const VoxelGrid& grid, const SlotTable& table,
                       std::span<const uint32_t> slots) = 0;
  virtual void commit() = 0;
  [[nodiscard]] virtual VoxelKey decode(const SlotTable& table, const RTCHit& hit) const = 0;
  [[nodiscard]] virtual std::size_t primitives() const = 0;
  /// Whether a block's geometry depends on its neighbours' occupancy (then MapScene also
  /// rebuilds the neighbour across a boundary layer that changed).
  [[nodiscard]] virtual bool rebuilds_neighbours() const { return false; }
};

/// One Embree user box per occupied voxel: the production backend (map_scene_user.cpp).
[[nodiscard]] std::unique_ptr<SceneBackend> make_voxel_boxes(RTCDevice device, bool fast_build);

/// Neighbour direction d in 0..5: -x, +x, -y, +y, -z, +z.
inline constexpr std::array<std::array<int, 3>, 6> kFaceDirs{
    {{-1, 0, 0}, {1, 0, 0}, {0, -1, 0}, {0, 1, 0}, {0, 0, -1}, {0, 0, 1}}};

}  // namespace vsep::detail
