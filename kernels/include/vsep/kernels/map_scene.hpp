#pragma once
// The Embree scene of the map: the occupied voxels of a VoxelGrid as ray-tracing geometry,
// so that a ray stops at the first occupied voxel and reports which voxel it hit (world frame,
// metres). Serves saliency projection (saliency_projection.hpp) and io's map export; the gain
// kernels do not use it (they walk the grid: gains.hpp, "Occlusion source").
//
// Geometry: one Embree box per occupied voxel (the fastest rays of the representations that
// were measured, bench/README.md "Map scene"; docs/kernels/map_scene.md). The alternatives it
// was chosen against (bit masks marched per block or 4^3 brick, the exposed faces) serve the
// tests and benchmarks only and live in tests/support/map_scene_backends.hpp; they plug in
// through the backend factory constructor and give the same results up to ties (a ray
// touching several voxels at the same distance; tests/test_map_scene.cpp).
//
// Queries: rays are [origin, origin + t dir], t in [0, t_max], dir of unit length (t in
// metres). The hit is the occupied voxel entered first and the distance at which the ray enters
// it. Rays should start outside occupied voxels (from inside one, the exposed-faces alternative
// reports the next exposed face, the others that voxel at distance 0). Embree is single precision:
// answers can differ from a double-precision DDA where a ray passes within ~1e-6 of the distance
// from the world origin of a voxel edge or corner.
//
// Threading: queries are const and may run concurrently. build() and update() need exclusive
// access. Batched *_parallel queries use TBB; bound them with a tbb::task_arena.
// Lifetime: the scene copies what it needs (block keys, occupancy masks) and holds no reference
// to the grid. Queries answer for the grid as at the last build()/update(); after occupancy
// changes call update() with the changed blocks (IntegrationResult::blocks_changed). A grid that
// was clear()ed (VoxelGrid::generation() changed) makes update() fall back to build(); update()
// with a different grid is a caller error.

#include <cstdint>
#include <functional>
#include <memory>
#include <optional>
#include <span>
#include <string>

#include "vsep/kernels/voxel_grid.hpp"

struct RTCDeviceTy;  // Embree's device (RTCDevice is RTCDeviceTy*)

namespace vsep {

struct MapSceneConfig {
  /// Embree's low build quality (Morton builder) for the scene and its geometries: cheaper
  /// updates for slightly slower rays (measured in bench/README.md, "Map scene").
  bool fast_build = true;
  /// Embree device configuration string (e.g. "threads=1"); empty for Embree's defaults.
  std::string embree_config;
};

namespace detail {
class SceneBackend;
}
/// Makes a scene's geometry backend on its Embree device (tests and benchmarks: the
/// alternatives of tests/support/map_scene_backends.hpp). The device is an RTCDevice.
using MapSceneBackendFactory =
    std::function<std::unique_ptr<detail::SceneBackend>(RTCDeviceTy* device, bool fast_build)>;

/// A ray in world coordinates, in single precision as Embree takes it.
struct MapRay {
  Vec3f origin_W = Vec3f::Zero();
  Vec3f dir_W = Vec3f::UnitZ();  // unit length
  float t_max_m = 0.0f;
};

struct MapHit {
  VoxelKey key;
  float distance_m = 0.0f;  // where the ray enters the voxel
  friend bool operator==(const MapHit&, const MapHit&) = default;
};

struct MapSceneStats {
  std::size_t blocks_with_geometry = 0;
  std::size_t primitives = 0;  // quads, boxes or blocks
  std::size_t occupied_voxels = 0;
  std::size_t blocks_rebuilt_last_update = 0;  // incl. neighbours, where the backend needs them
};

class MapScene {
 public:
  /// Creates its own Embree device (an Embree config string it rejects throws); voxel boxes.
  explicit MapScene(const MapSceneConfig& config = {});
  /// The same with another geometry backend (tests and benchmarks).
  MapScene(const MapSceneConfig& config, MapSceneBackendFactory backend);
  ~MapScene();
  MapScene(MapScene&&) noexcept;
  MapScene& operator=(MapScene&&) noexcept;
  MapScene(const MapScene&) = delete;
  MapScene& operator=(const MapScene&) = delete;

  [[nodiscard]] const MapSceneConfig& config() const;

  /// Builds the scene from every block of the grid. Throws std::runtime_error on an
  /// Embree error (out of memory).
  void build(const VoxelGrid& grid);
  /// Rebuilds the blocks in `changed_blocks` (grid block indices; any order, duplicates
  /// fine) and, where needed, their neighbours. Blocks allocated since the last build or
  /// update are picked up if listed.
  void update(const VoxelGrid& grid, std::span<const uint32_t> changed_blocks);

  /// The first occupied voxel along the ray, or nullopt.
  [[nodiscard]] std::optional<MapHit> first_hit(const MapRay& ray) const;
  [[nodiscard]] std::optional<MapHit> first_hit(const Vec3d& origin_W, const Vec3d& dir_W,
                                                double t_max_m) const;
  /// Batched first_hit on the calling thread (Embree ray streams); out.size() == rays.size().
  void first_hits(std::span<const MapRay> rays, std::span<std::optional<MapHit>> out) const;
  /// Same, split across TBB threads. Results do not depend on the thread count.
  void first_hits_parallel(std::span<const MapRay> rays,
                           std::span<std::optional<MapHit>> out) const;

  /// True when an occupied voxel other than the one containing `to` lies on the segment
  /// from `from` to the point where it enters that voxel; the target voxel never occludes
  /// itself. Voxels entered at the same distance as the target (a ray through an edge of
  /// the target) do not occlude it.
  [[nodiscard]] bool occluded(const Vec3d& from, const Vec3d& to) const;
  /// Batched: out[i] = occluded(from, targets[i]) as 0/1, on the calling thread.
  void occluded(const Vec3d& from, std::span<const Vec3d> targets, std::span<uint8_t> out) const;
  /// Same, split across TBB threads.
  void occluded_parallel(const Vec3d& from, std::span<const Vec3d> targets,
                         std::span<uint8_t> out) const;

  [[nodiscard]] MapSceneStats stats() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace vsep
