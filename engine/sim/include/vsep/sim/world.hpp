#pragma once
// The simulated world: a SceneSpec turned into triangles (an Embree WorldScene) plus the
// ground truth the evaluation needs (object names, salient flags, bounds) and collision
// checks of the robot's box against the true geometry.
//
// Object ids: object i of the spec has id i; every part of it is tessellated into a mesh
// with that id, so rays and rendered id images report objects, not parts.
//
// Threading and lifetime: a World is immutable after construction; all const methods may be
// called concurrently. Cameras and robots keep a reference to it, so it must outlive them.

#include <optional>
#include <span>
#include <string>
#include <utility>
#include <vector>

#include "vsep/sim/scene_spec.hpp"
#include "vsep/sim/world_scene.hpp"

namespace vsep::sim {

/// The robot's collision box, Table I: 0.85 x 0.85 x 0.25 m, axis-aligned, centred on the
/// robot's position (the yaw is not applied, as in NBVP).
inline const Vec3d kCollisionBoxSize_m{0.85, 0.85, 0.25};

/// Objects must lie within the bounds grown by this much: walls and floors may sit on or
/// just outside V^E, anything further out is a mistake in the scene.
inline constexpr double kBoundsSlack_m = 0.5;

/// What is wrong with a part (non-finite pose, zero or negative size, NaN, too few or too
/// many segments, bad mesh indices, a degenerate mesh, colours outside [0, 1], a texture that
/// is not CV_8UC3 or a textured mesh without uv), or nullopt if it is fine.
[[nodiscard]] std::optional<std::string> check_part(const PartSpec& part);

/// The part as a triangle mesh in world coordinates with its material; uv follow the part
/// frames of scene_spec.hpp (stretched once per face, or in tiles of texture_tile_m).
/// Precondition: check_part(part) is nullopt.
[[nodiscard]] WorldMesh tessellate(const PartSpec& part, uint32_t object_id);

/// World-frame axis-aligned bounds of a part's or an object's surface.
[[nodiscard]] Aabb part_bounds(const PartSpec& part);
[[nodiscard]] Aabb object_bounds(const ObjectSpec& object);

/// The collision box of the robot centred at p.
[[nodiscard]] inline Aabb box_at(const Vec3d& p, const Vec3d& size = kCollisionBoxSize_m) {
  return {p - 0.5 * size, p + 0.5 * size};
}

/// True if the part's surface intersects the box (exact triangle-box overlap test) or the
/// box's centre lies inside the part's solid (box, cylinder, sphere; quads and meshes have
/// no inside).
[[nodiscard]] bool part_collides(const PartSpec& part, const Aabb& box_W);

/// Index of the first object that collides with the box, or nullopt.
[[nodiscard]] std::optional<std::size_t> first_colliding_object(std::span<const ObjectSpec> objects,
                                                                const Aabb& box_W);

class World {
 public:
  /// Builds the Embree scene. Throws std::invalid_argument naming the object and part if a
  /// part fails check_part, or if the bounds are not a valid box (scene files are checked
  /// with file and line by io/scene_file.hpp before they get here).
  explicit World(SceneSpec spec);

  [[nodiscard]] const SceneSpec& spec() const { return spec_; }
  [[nodiscard]] const WorldScene& scene() const { return scene_; }
  [[nodiscard]] const Aabb& bounds() const { return spec_.bounds; }
  [[nodiscard]] const State4& start() const { return spec_.start; }

  [[nodiscard]] std::size_t num_objects() const { return spec_.objects.size(); }
  [[nodiscard]] const ObjectSpec& object(std::size_t id) const { return spec_.objects[id]; }
  [[nodiscard]] const Aabb& object_bounds(std::size_t id) const { return object_bounds_[id]; }
  /// Ground truth: ids of the objects marked salient, ascending.
  [[nodiscard]] const std::vector<uint32_t>& salient_objects() const { return salient_; }
  [[nodiscard]] bool is_salient(uint32_t id) const {
    return id < spec_.objects.size() && spec_.objects[id].salient;
  }

  /// First object colliding with the box, or nullopt.
  [[nodiscard]] std::optional<std::size_t> colliding_object(const Aabb& box_W) const;
  /// True if the box lies wholly inside one solid part: its centre is inside the part (the
  /// exact shape) and no triangle of the scene meets the box. (A quad has no inside.) No ray
  /// from outside the solids can reach such a box, unless it is thinner than the sliver
  /// between a curved part's mesh and its exact shape.
  [[nodiscard]] bool inside_solid(const Aabb& box_W) const;
  /// True if the robot's collision box at p lies inside the bounds and touches nothing.
  [[nodiscard]] bool is_free(const Vec3d& p, const Vec3d& box_size = kCollisionBoxSize_m) const;
  /// The first of the points a + (b - a) k / n, k = 0..n, n = ceil(|b - a| / step_m) (at
  /// least 1), at which is_free(·, box_size) is false, or nullopt: the check of a straight
  /// flight from a to b. With `skip_a`, k starts at 1 (a was checked as the previous
  /// segment's end). Non-finite a or b, or step_m <= 0, give a (at most 10^7 steps).
  [[nodiscard]] std::optional<Vec3d> first_collision(const Vec3d& a, const Vec3d& b,
                                                     const Vec3d& box_size, double step_m,
                                                     bool skip_a = false) const;

 private:
  SceneSpec spec_;
  std::vector<Aabb> object_bounds_;
  std::vector<uint32_t> salient_;
  std::vector<std::pair<std::size_t, std::size_t>> mesh_part_;  // mesh -> (object, part)
  std::vector<Aabb> mesh_bounds_;
  WorldScene scene_;
};

}  // namespace vsep::sim
