#pragma once
// The Embree scene of a simulated world: triangle meshes with a surface material each, for
// the simulated camera and for ground-truth queries (which object does a ray hit, is a point
// visible from a pose).
//
// This is the world the robot flies in, not its map: the map's own Embree scene of occupied
// voxels is a separate kernel. Meshes are given in world coordinates (metres, z up).
//
// Every mesh belongs to an object (`WorldMesh::object_id`; several meshes may share one, e.g.
// the parts of a mannequin); a hit reports both the mesh (Embree geometry id) and its object.
// Triangles are two-sided. The scene is built once, with Embree's robust traversal
// (RTC_SCENE_FLAG_ROBUST) so rays through shared edges do not slip between triangles.
//
// Threading and lifetime: construction builds the BVH (Embree may use TBB worker threads).
// After that the scene is immutable and every const query may be called concurrently from
// any number of threads. The scene is move-only; it shares one process-wide Embree device
// with the other WorldScenes (created on first use, released with the last scene).

#include <array>
#include <cstdint>
#include <limits>
#include <memory>
#include <opencv2/core/mat.hpp>
#include <span>
#include <vector>

#include "vsep/kernels/geometry.hpp"

namespace vsep {

using Vec2f = Eigen::Vector2f;

/// Surface appearance. The albedo is `rgb` times the texture colour (if any). Texture
/// coordinates: u to the right and v up in the image, (0, 0) the bottom-left corner of the
/// image and (1, 1) the top-right, so an image shown on a quad is seen upright and unmirrored
/// from the side its uv frame faces. Textures are sampled bilinearly.
struct SurfaceMaterial {
  Vec3f rgb = Vec3f::Constant(0.7f);  // linear factor in [0, 1], red-green-blue order
  cv::Mat texture;                    // empty or CV_8UC3 in OpenCV's BGR order
  bool repeat = false;                // wrap uv outside [0, 1] (tiling); else clamp to the edge
};

struct WorldMesh {
  std::vector<Vec3f> vertices_W;
  std::vector<Vec2f> uv;  // empty, or one per vertex
  std::vector<std::array<uint32_t, 3>> triangles;
  SurfaceMaterial material;
  uint32_t object_id = 0;
};

inline constexpr uint32_t kNoHit = std::numeric_limits<uint32_t>::max();

/// A ray o + t d, t in [t_min, t_max]. d need not be unit length: t is in units of |d|
/// (the camera uses d with unit optical-axis component, so t is z-depth).
struct WorldRay {
  Vec3f origin = Vec3f::Zero();
  Vec3f dir = Vec3f::UnitZ();
  float t_min = 0.0f;
  float t_max = std::numeric_limits<float>::infinity();
};

struct WorldHit {
  float t = std::numeric_limits<float>::infinity();
  uint32_t mesh = kNoHit;    // index into the meshes the scene was built from
  uint32_t object = kNoHit;  // WorldMesh::object_id of that mesh
  uint32_t triangle = 0;
  float u = 0.0f, v = 0.0f;        // barycentrics: p = (1-u-v) p0 + u p1 + v p2
  Vec3f normal_W = Vec3f::Zero();  // unit geometric normal, facing the ray origin

  [[nodiscard]] bool hit() const { return mesh != kNoHit; }
};

/// How rays passed to a batched query relate to each other: coherent rays (one camera tile)
/// let Embree trace them as packets.
enum class RayCoherence { kCoherent, kIncoherent };

class WorldScene {
 public:
  /// Builds the scene. Throws std::invalid_argument naming the mesh and field for
  /// non-finite vertices, triangle indices out of range, a uv count that is neither 0 nor
  /// the vertex count, or a texture that is not CV_8UC3; std::runtime_error if Embree fails.
  /// Meshes without triangles are kept (they never get hit).
  explicit WorldScene(std::vector<WorldMesh> meshes);
  ~WorldScene();
  WorldScene(WorldScene&&) noexcept;
  WorldScene& operator=(WorldScene&&) noexcept;
  WorldScene(const WorldScene&) = delete;
  WorldScene& operator=(const WorldScene&) = delete;

  /// Closest hit along the ray, or a hit() == false result.
  [[nodiscard]] WorldHit intersect(const WorldRay& ray) const;
  /// Closest hits of many rays (hits.size() == rays.size()).
  void intersect(std::span<const WorldRay> rays, std::span<WorldHit> hits,
                 RayCoherence coherence) const;

  /// True if anything lies on the ray within [t_min, t_max].
  [[nodiscard]] bool occluded(const WorldRay& ray) const;
  /// True if the segment from `from_W` to `to_W` is free of surfaces except within
  /// `end_tolerance_m` of `to_W` (so a point on a surface is visible from in front of it).
  [[nodiscard]] bool visible(const Vec3d& from_W, const Vec3d& to_W,
                             double end_tolerance_m = 1e-3) const;

  [[nodiscard]] std::size_t num_meshes() const { return meshes_.size(); }
  [[nodiscard]] const WorldMesh& mesh(std::size_t i) const { return meshes_[i]; }
  [[nodiscard]] std::span<const WorldMesh> meshes() const { return meshes_; }
  [[nodiscard]] std::size_t num_triangles() const { return num_triangles_; }
  /// Bounding box of all vertices (invalid, i.e. min = max = 0, for an empty scene).
  [[nodiscard]] const Aabb& bounds() const { return bounds_; }

  /// Texture coordinates of a hit (zero if its mesh has none).
  [[nodiscard]] Vec2f uv_of(const WorldHit& hit) const;
  /// Albedo in [0, 1] (red-green-blue) at a hit: material colour times the texture sampled
  /// bilinearly at the hit's uv.
  [[nodiscard]] Vec3f albedo_of(const WorldHit& hit) const;

 private:
  struct Embree;  // device + scene handles, defined in the .cpp (keeps rtcore.h private)
  /// What albedo_of needs per mesh, resolved once (the renderer calls it per pixel).
  struct Surface {
    Vec3f rgb;
    const uint8_t* texels = nullptr;  // into material.texture, or null: untextured
    int width = 0, height = 0;
    std::size_t step = 0;
    bool repeat = false;
  };
  std::vector<WorldMesh> meshes_;
  std::vector<Surface> surfaces_;
  std::size_t num_triangles_ = 0;
  Aabb bounds_;
  std::unique_ptr<Embree> embree_;
};

/// Bilinear sample of a CV_8UC3 BGR texture at (u, v) (conventions of SurfaceMaterial),
/// returned as red-green-blue in [0, 1].
[[nodiscard]] Vec3f sample_texture(const cv::Mat& bgr, const Vec2f& uv, bool repeat);

}  // namespace vsep
