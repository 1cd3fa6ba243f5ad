#pragma once
// Exporting a voxel map for people: a coloured PLY mesh or point cloud, and a rendered
// image, both in the voxel colours of the paper's Fig. 6 (salient orange, inhibited green,
// normal blue; free and unknown voxels are not drawn).
//
// PLY: binary little-endian (format binary_little_endian 1.0), which MeshLab, CloudCompare,
// Open3D and Blender read. Vertices carry float x, y, z (world frame, metres) and uchar
// red, green, blue. As cubes (the default) each occupied voxel is 8 vertices and 6 quad
// faces ("property list uchar int vertex_indices", counter-clockwise seen from outside);
// as points each voxel is one vertex at its centre. Voxels are written in block-key order
// then voxel index order, so equal maps give equal files.
//
// Image: the occupied voxels are ray traced with the kernels' MapScene (Embree), one ray per
// pixel through a pinhole camera, shaded by a fixed directional light plus ambient, with
// voxel edges darkened so single voxels stay readable; an optional polyline (e.g. the flown
// path) and markers are drawn over it, projected with the same camera (not occluded).
// The camera is given (T_W_C in the optical frame: x right, y down, z forward) or chosen
// automatically: an oblique view from the given azimuth and elevation that frames the
// bounding box of the occupied voxels (the grid's bounds when there are none).
//
// Files are written atomically (a temporary file in the same directory, then a rename), so
// a failed write never leaves a torn file; errors throw MapExportError naming the file.
// Threading: the functions share no state; render_map traces its rays with TBB, so run it
// inside a tbb::task_arena to bound the threads; the image does not depend on the count.

#include <filesystem>
#include <opencv2/core/mat.hpp>
#include <optional>
#include <span>
#include <stdexcept>
#include <string>
#include <vector>

#include "vsep/kernels/geometry.hpp"
#include "vsep/kernels/map_scene.hpp"
#include "vsep/kernels/voxel_grid.hpp"

namespace vsep::io {

class MapExportError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// 8-bit colour, red-green-blue order.
struct Rgb8 {
  uint8_t r = 0, g = 0, b = 0;
  friend bool operator==(const Rgb8&, const Rgb8&) = default;
};

/// Fig. 6 colours.
inline constexpr Rgb8 kSalientRgb{255, 140, 0};    // orange
inline constexpr Rgb8 kInhibitedRgb{40, 170, 60};  // green
inline constexpr Rgb8 kNormalRgb{50, 100, 220};    // blue

/// Colour of an occupied state (normal, salient, inhibited); nullopt for free and unknown.
[[nodiscard]] std::optional<Rgb8> voxel_colour(VoxelState s);

enum class PlyGeometry : uint8_t { kCubes = 0, kPoints };

struct PlyOptions {
  PlyGeometry geometry = PlyGeometry::kCubes;
  /// Cube edge over the voxel size, in (0, 1]; below 1 leaves gaps between voxels.
  double cube_scale = 1.0;
  /// Only voxels whose centre lies inside the grid's bounds V^E (not the margin).
  bool in_bounds_only = false;
};

struct PlyStats {
  std::size_t voxels = 0;
  std::size_t vertices = 0;
  std::size_t faces = 0;
};

/// Writes the occupied voxels of `grid` to `path` as binary little-endian PLY. Throws
/// std::invalid_argument for bad options, MapExportError when the file cannot be written.
PlyStats write_map_ply(const VoxelGrid& grid, const std::filesystem::path& path,
                       const PlyOptions& options = {});
/// The bytes write_map_ply writes (for tests and callers that store elsewhere).
[[nodiscard]] std::vector<uint8_t> encode_map_ply(const VoxelGrid& grid,
                                                  const PlyOptions& options = {},
                                                  PlyStats* stats = nullptr);

/// A point drawn over the image.
struct MapMarker {
  Vec3d position_W = Vec3d::Zero();
  Rgb8 colour{220, 20, 20};
  int radius_px = 6;
};

struct MapRenderOptions {
  int width_px = 1280;
  int height_px = 720;
  double fov_v_deg = 50.0;  // vertical field of view; square pixels
  /// Camera pose (optical frame); nullopt: the automatic oblique view below.
  std::optional<Pose> T_W_C;
  double azimuth_deg = -135.0;  // automatic view: direction from the centre to the camera,
  double elevation_deg = 40.0;  // azimuth about +z from +x, elevation above the xy plane
  double frame_margin = 1.1;    // automatic view: >= 1, slack around the bounding sphere

  std::vector<Vec3d> path_W;  // polyline drawn over the image; fewer than 2 points: none
  Rgb8 path_colour{20, 20, 20};
  int path_thickness_px = 2;
  std::vector<MapMarker> markers;

  Rgb8 background{255, 255, 255};
  /// Towards the light; from the side of the default automatic view, so that its three
  /// visible face directions get three different shades.
  Vec3d light_dir_W = Vec3d(-0.4, -0.7, 1.0).normalized();
  double ambient = 0.5;  // shade = ambient + diffuse max(0, n.l)
  double diffuse = 0.5;
  double edge_width = 0.08;  // darkened border of each face, as a fraction of the voxel

  /// Throws std::invalid_argument naming the field.
  void validate() const;
};

/// The camera an image is rendered with.
struct MapCamera {
  PinholeIntrinsics K;
  Pose T_W_C = Pose::Identity();
};

/// Optical-frame pose of a camera at eye_W looking at target_W with the image's up towards
/// +z (towards +y when looking straight up or down). eye_W != target_W.
[[nodiscard]] Pose camera_looking_at(const Vec3d& eye_W, const Vec3d& target_W);

/// The camera render_map uses for these options: options.T_W_C, or the automatic view.
[[nodiscard]] MapCamera map_camera(const VoxelGrid& grid, const MapRenderOptions& options);

/// Renders the occupied voxels, the path and the markers; CV_8UC3 BGR of the options' size.
/// Builds a MapScene of the grid (Embree). Throws std::invalid_argument for bad options.
[[nodiscard]] cv::Mat render_map(const VoxelGrid& grid, const MapRenderOptions& options = {});
/// Same with a scene the caller keeps (built or updated from `grid`).
[[nodiscard]] cv::Mat render_map(const VoxelGrid& grid, const MapScene& scene,
                                 const MapRenderOptions& options = {});

/// render_map, written to `path` as PNG; returns the image so callers can compose.
cv::Mat render_map_png(const VoxelGrid& grid, const std::filesystem::path& path,
                       const MapRenderOptions& options = {});

/// Writes `bytes` to `path` atomically (temporary file in the same directory, fsync,
/// rename); throws MapExportError naming the file. Used for every file of this header.
void write_file_atomically(const std::filesystem::path& path, std::span<const uint8_t> bytes);

}  // namespace vsep::io
