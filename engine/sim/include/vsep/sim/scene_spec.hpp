#pragma once
// A simulated scene as plain data: the exploration bounds V^E, the start state and the
// objects, each made of one or more parts (box, quad, cylinder, sphere, triangle mesh) with
// an appearance. This is what a scene file describes (io/scene_file.hpp parses it) and what
// World builds the Embree scene from. It holds resolved data only (meshes loaded, textures
// as images), so it does not depend on any file format.
//
// Part frames: every part has a pose T_W_P (part -> world) and its geometry in that frame:
//   box       centred at the origin, full extents `size`, faces along the axes;
//   quad      centred at the origin in the x-y plane, width size.x() along x ("right"),
//             height size.y() along y ("up"), front face towards +z (uv upright from there);
//   cylinder  axis z, centred at the origin, radius and height;
//   sphere    centred at the origin, radius;
//   mesh      vertices as given (already scaled), uv optional.

#include <cstdint>
#include <opencv2/core/mat.hpp>
#include <string>
#include <vector>

#include "vsep/sim/world_scene.hpp"

namespace vsep::sim {

enum class ShapeKind : uint8_t { kBox, kQuad, kCylinder, kSphere, kMesh };

[[nodiscard]] const char* to_string(ShapeKind k);

struct Appearance {
  Vec3f rgb = Vec3f::Constant(0.7f);  // red-green-blue in [0, 1]; multiplies the texture
  cv::Mat texture;                    // empty or CV_8UC3 BGR
  /// Texture tile size in metres (u, v); zero: the texture is stretched once over each face
  /// (a poster), otherwise it repeats every tile (a floor).
  Eigen::Vector2d texture_tile_m = Eigen::Vector2d::Zero();
};

struct PartSpec {
  ShapeKind kind = ShapeKind::kBox;
  Pose T_W_P = Pose::Identity();
  Vec3d size = Vec3d::Zero();  // box: extents x y z; quad: width, height (z unused)
  double radius_m = 0.0;       // cylinder, sphere
  double height_m = 0.0;       // cylinder
  int segments = 24;           // cylinder and sphere tessellation (around the axis)
  // kMesh only, in the part frame:
  std::vector<Vec3f> mesh_vertices;
  std::vector<Vec2f> mesh_uv;  // empty or one per vertex
  std::vector<std::array<uint32_t, 3>> mesh_triangles;
  Appearance appearance;
};

struct ObjectSpec {
  std::string name;
  bool salient = false;  // ground truth for evaluation only; the planner never reads it
  std::vector<PartSpec> parts;
};

struct SceneSpec {
  std::string name;
  Aabb bounds;   // V^E, the volume to explore
  State4 start;  // xi_init
  std::vector<ObjectSpec> objects;
};

}  // namespace vsep::sim
