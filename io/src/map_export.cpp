#include "vsep/io/map_export.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <numbers>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "vsep/io/atomic_file.hpp"

namespace vsep::io {
namespace {

constexpr double kDegToRad = std::numbers::pi / 180.0;

/// Little-endian byte sink (x86-64 and aarch64 are little-endian; asserted below).
struct Bytes {
  std::vector<uint8_t> out;
  template <class T>
  void put(T v) {
    const auto* p = reinterpret_cast<const uint8_t*>(&v);
    out.insert(out.end(), p, p + sizeof(T));
  }
  void put(const std::string& s) { out.insert(out.end(), s.begin(), s.end()); }
};
static_assert(std::endian::native == std::endian::little, "PLY writer assumes little-endian");

struct ColouredVoxel {
  Vec3d centre_W;
  Rgb8 colour;
};

/// Occupied voxels in block-key order, then voxel index order (deterministic output).
std::vector<ColouredVoxel> occupied_voxels(const VoxelGrid& grid, bool in_bounds_only) {
  std::vector<uint32_t> order(grid.num_blocks());
  for (uint32_t i = 0; i < order.size(); ++i)
    order[i] = i;
  std::sort(order.begin(), order.end(),
            [&](uint32_t a, uint32_t b) { return grid.block_key(a) < grid.block_key(b); });
  std::vector<ColouredVoxel> voxels;
  for (const uint32_t bi : order) {
    const VoxelBlock& b = grid.block(bi);
    if (b.occupied_count == 0) continue;
    for (int v = 0; v < kBlockVoxels; ++v) {
      if (!b.is_known(v)) continue;
      const std::optional<Rgb8> c = voxel_colour(grid.state_in(b, v));
      if (!c) continue;
      const VoxelKey k = voxel_of(grid.block_key(bi), v);
      if (in_bounds_only && !grid.in_bounds(k)) continue;
      voxels.push_back({grid.center_of(k), *c});
    }
  }
  return voxels;
}

/// Corners of the unit cube: bit 0 = +x, bit 1 = +y, bit 2 = +z.
/// Faces counter-clockwise seen from outside (outward normal by the right-hand rule).
constexpr int kCubeFaces[6][4] = {{0, 4, 6, 2}, {1, 3, 7, 5}, {0, 1, 5, 4},
                                  {2, 6, 7, 3}, {0, 2, 3, 1}, {4, 5, 7, 6}};

}  // namespace

Pose camera_looking_at(const Vec3d& eye_W, const Vec3d& target_W) {
  const Vec3d z = (target_W - eye_W).normalized();
  Vec3d up = Vec3d::UnitZ();
  if (std::abs(z.dot(up)) > 0.999) up = Vec3d::UnitY();  // looking straight up or down
  const Vec3d x = z.cross(up).normalized();              // right
  const Vec3d y = z.cross(x);                            // down
  Pose T = Pose::Identity();
  T.linear().col(0) = x;
  T.linear().col(1) = y;
  T.linear().col(2) = z;
  T.translation() = eye_W;
  return T;
}

namespace {

/// Bounding box of the occupied voxels (their cubes); the grid's bounds if none.
Aabb occupied_bounds(const VoxelGrid& grid) {
  Aabb box;
  box.min = Vec3d::Constant(std::numeric_limits<double>::infinity());
  box.max = -box.min;
  bool any = false;
  const double h = 0.5 * grid.resolution();
  for (uint32_t bi = 0; bi < grid.num_blocks(); ++bi) {
    const VoxelBlock& b = grid.block(bi);
    if (b.occupied_count == 0) continue;
    for (int v = 0; v < kBlockVoxels; ++v) {
      if (!b.is_known(v) || !is_occupied(grid.state_in(b, v))) continue;
      const Vec3d c = grid.center_of(voxel_of(grid.block_key(bi), v));
      box.min = box.min.cwiseMin(c - Vec3d::Constant(h));
      box.max = box.max.cwiseMax(c + Vec3d::Constant(h));
      any = true;
    }
  }
  return any ? box : grid.bounds();
}

cv::Scalar bgr(const Rgb8& c) {
  return {static_cast<double>(c.b), static_cast<double>(c.g), static_cast<double>(c.r)};
}

/// Projects a camera-frame point (z > 0) to pixel coordinates.
cv::Point2d project(const PinholeIntrinsics& K, const Vec3d& p_C) {
  return {K.fx * p_C.x() / p_C.z() + K.cx, K.fy * p_C.y() / p_C.z() + K.cy};
}

void draw_overlays(cv::Mat& image, const MapCamera& cam, const MapRenderOptions& o) {
  const Pose T_C_W = cam.T_W_C.inverse();
  constexpr double kNearM = 1e-3;
  // cv::line takes integer points; 4 fractional bits keep sub-pixel positions.
  constexpr int kShift = 4;
  const auto fixed = [](const cv::Point2d& p) {
    return cv::Point(static_cast<int>(std::lround(p.x * (1 << kShift))),
                     static_cast<int>(std::lround(p.y * (1 << kShift))));
  };
  const auto visible = [&](const cv::Point2d& p) {  // keeps cv's fixed-point range safe
    const double lim = 4.0 * std::max(image.cols, image.rows);
    return std::abs(p.x) < lim && std::abs(p.y) < lim;
  };
  for (std::size_t i = 0; i + 1 < o.path_W.size(); ++i) {
    Vec3d a = T_C_W * o.path_W[i];
    Vec3d b = T_C_W * o.path_W[i + 1];
    if (a.z() < kNearM && b.z() < kNearM) continue;
    // Clip the segment to the near plane.
    if (a.z() < kNearM) a = a + (b - a) * ((kNearM - a.z()) / (b.z() - a.z()));
    if (b.z() < kNearM) b = b + (a - b) * ((kNearM - b.z()) / (a.z() - b.z()));
    const cv::Point2d pa = project(cam.K, a), pb = project(cam.K, b);
    if (!visible(pa) || !visible(pb)) continue;
    cv::line(image, fixed(pa), fixed(pb), bgr(o.path_colour), o.path_thickness_px, cv::LINE_AA,
             kShift);
  }
  for (const MapMarker& m : o.markers) {
    const Vec3d p = T_C_W * m.position_W;
    if (p.z() < kNearM) continue;
    const cv::Point2d q = project(cam.K, p);
    if (!visible(q)) continue;
    cv::circle(image, fixed(q), m.radius_px << kShift, bgr(m.colour), cv::FILLED, cv::LINE_AA,
               kShift);
    cv::circle(image, fixed(q), m.radius_px << kShift, cv::Scalar(0, 0, 0), 1, cv::LINE_AA, kShift);
  }
}

}  // namespace

std::optional<Rgb8> voxel_colour(VoxelState s) {
  switch (s) {
    case VoxelState::kOccupiedNormal:
      return kNormalRgb;
    case VoxelState::kOccupiedSalient:
      return kSalientRgb;
    case VoxelState::kOccupiedInhibited:
      return kInhibitedRgb;
    case VoxelState::kUnknown:
    case VoxelState::kFree:
      break;
  }
  return std::nullopt;
}

// --- PLY ---------------------------------------------------------------------------

std::vector<uint8_t> encode_map_ply(const VoxelGrid& grid, const PlyOptions& options,
                                    PlyStats* stats) {
  if (!std::isfinite(options.cube_scale) || options.cube_scale <= 0.0 || options.cube_scale > 1.0)
    throw std::invalid_argument("PlyOptions.cube_scale must be in (0, 1]");
  const std::vector<ColouredVoxel> voxels = occupied_voxels(grid, options.in_bounds_only);
  const bool cubes = options.geometry == PlyGeometry::kCubes;
  const std::size_t n_vertices = voxels.size() * (cubes ? 8 : 1);
  const std::size_t n_faces = cubes ? voxels.size() * 6 : 0;

  std::string header =
      "ply\nformat binary_little_endian 1.0\ncomment vsep voxel map: salient orange, inhibited "
      "green, normal blue (Fig. 6)\n";
  header += "comment resolution_m " + std::to_string(grid.resolution()) + "\n";
  header += "element vertex " + std::to_string(n_vertices) + "\n";
  header +=
      "property float x\nproperty float y\nproperty float z\nproperty uchar red\nproperty uchar "
      "green\nproperty uchar blue\n";
  if (cubes) {
    header += "element face " + std::to_string(n_faces) + "\n";
    header += "property list uchar int vertex_indices\n";
  }
  header += "end_header\n";

  Bytes w;
  w.out.reserve(header.size() + n_vertices * 15 + n_faces * 17);
  w.put(header);
  const double h = 0.5 * grid.resolution() * options.cube_scale;
  for (const ColouredVoxel& v : voxels) {
    for (int corner = 0; corner < (cubes ? 8 : 1); ++corner) {
      Vec3d p = v.centre_W;
      if (cubes)
        for (int a = 0; a < 3; ++a)
          p[a] += ((corner >> a) & 1) != 0 ? h : -h;
      w.put(static_cast<float>(p.x()));
      w.put(static_cast<float>(p.y()));
      w.put(static_cast<float>(p.z()));
      w.put(v.colour.r);
      w.put(v.colour.g);
      w.put(v.colour.b);
    }
  }
  if (cubes) {
    if (n_vertices > static_cast<std::size_t>(std::numeric_limits<int32_t>::max()))
      throw std::invalid_argument("write_map_ply: too many voxels for 32-bit PLY indices");
    for (std::size_t i = 0; i < voxels.size(); ++i) {
      const auto base = static_cast<int32_t>(8 * i);
      for (const auto& f : kCubeFaces) {
        w.put(uint8_t{4});
        for (const int c : f)
          w.put(static_cast<int32_t>(base + c));
      }
    }
  }
  if (stats != nullptr) *stats = {voxels.size(), n_vertices, n_faces};
  return std::move(w.out);
}

PlyStats write_map_ply(const VoxelGrid& grid, const std::filesystem::path& path,
                       const PlyOptions& options) {
  PlyStats stats;
  const std::vector<uint8_t> bytes = encode_map_ply(grid, options, &stats);
  write_file_atomically(path, bytes);
  return stats;
}

// --- rendering ---------------------------------------------------------------------

void MapRenderOptions::validate() const {
  const auto fail = [](const std::string& f, const std::string& what) {
    throw std::invalid_argument("MapRenderOptions." + f + " " + what);
  };
  if (width_px < 1 || height_px < 1 || width_px > 16384 || height_px > 16384)
    fail("width_px/height_px", "must be in [1, 16384]");
  if (!std::isfinite(fov_v_deg) || fov_v_deg <= 0.0 || fov_v_deg >= 170.0)
    fail("fov_v_deg", "must be in (0, 170)");
  if (T_W_C && !is_finite(*T_W_C)) fail("T_W_C", "must be finite");
  if (!std::isfinite(azimuth_deg)) fail("azimuth_deg", "must be finite");
  if (!std::isfinite(elevation_deg) || std::abs(elevation_deg) > 90.0)
    fail("elevation_deg", "must be in [-90, 90]");
  if (!std::isfinite(frame_margin) || frame_margin < 1.0) fail("frame_margin", "must be >= 1");
  if (path_thickness_px < 1) fail("path_thickness_px", "must be >= 1");
  for (const Vec3d& p : path_W)
    if (!p.allFinite()) fail("path_W", "must hold finite points");
  for (const MapMarker& m : markers)
    if (!m.position_W.allFinite() || m.radius_px < 1)
      fail("markers", "must have finite positions and radius_px >= 1");
  if (!light_dir_W.allFinite() || light_dir_W.norm() < 1e-9)
    fail("light_dir_W", "must be a finite non-zero vector");
  if (!std::isfinite(ambient) || !std::isfinite(diffuse) || ambient < 0.0 || diffuse < 0.0)
    fail("ambient/diffuse", "must be finite and >= 0");
  if (!std::isfinite(edge_width) || edge_width < 0.0 || edge_width >= 0.5)
    fail("edge_width", "must be in [0, 0.5)");
}

MapCamera map_camera(const VoxelGrid& grid, const MapRenderOptions& o) {
  o.validate();
  MapCamera cam;
  cam.K.width = o.width_px;
  cam.K.height = o.height_px;
  cam.K.fy = 0.5 * o.height_px / std::tan(0.5 * o.fov_v_deg * kDegToRad);
  cam.K.fx = cam.K.fy;
  cam.K.cx = 0.5 * (o.width_px - 1);
  cam.K.cy = 0.5 * (o.height_px - 1);
  if (o.T_W_C) {
    cam.T_W_C = *o.T_W_C;
    return cam;
  }
  const Aabb box = occupied_bounds(grid);
  const Vec3d centre = 0.5 * (box.min + box.max);
  const double radius = std::max(0.5 * (box.max - box.min).norm(), grid.resolution());
  const double half_fov = std::min(std::atan(0.5 * (o.height_px - 1) / cam.K.fy),
                                   std::atan(0.5 * (o.width_px - 1) / cam.K.fx));
  const double distance = radius * o.frame_margin / std::sin(std::max(half_fov, 1e-3));
  const double az = o.azimuth_deg * kDegToRad, el = o.elevation_deg * kDegToRad;
  const Vec3d dir(std::cos(el) * std::cos(az), std::cos(el) * std::sin(az), std::sin(el));
  cam.T_W_C = camera_looking_at(centre + distance * dir, centre);
  return cam;
}

cv::Mat render_map(const VoxelGrid& grid, const MapScene& scene, const MapRenderOptions& o) {
  const MapCamera cam = map_camera(grid, o);  // validates
  const int W = o.width_px, H = o.height_px;
  const Vec3d eye = cam.T_W_C.translation();
  const Eigen::Matrix3d R = cam.T_W_C.linear();
  // Far enough to reach every voxel of the map extent.
  double t_max = 0.0;
  const Aabb& ext = grid.extent();
  for (int c = 0; c < 8; ++c) {
    const Vec3d corner((c & 1) != 0 ? ext.max.x() : ext.min.x(),
                       (c & 2) != 0 ? ext.max.y() : ext.min.y(),
                       (c & 4) != 0 ? ext.max.z() : ext.min.z());
    t_max = std::max(t_max, (corner - eye).norm());
  }
  std::vector<MapRay> rays(static_cast<std::size_t>(W) * static_cast<std::size_t>(H));
  for (int v = 0; v < H; ++v)
    for (int u = 0; u < W; ++u) {
      MapRay& r = rays[static_cast<std::size_t>(v) * W + u];
      r.origin_W = eye.cast<float>();
      r.dir_W = (R * cam.K.unproject(u, v)).normalized().cast<float>();
      r.t_max_m = static_cast<float>(t_max);
    }
  std::vector<std::optional<MapHit>> hits(rays.size());
  scene.first_hits_parallel(rays, hits);

  cv::Mat image(H, W, CV_8UC3, bgr(o.background));
  const Vec3d light = o.light_dir_W.normalized();
  const double h = 0.5 * grid.resolution();
  const double edge = 1.0 - 2.0 * o.edge_width;
  for (int v = 0; v < H; ++v) {
    auto* row = image.ptr<cv::Vec3b>(v);
    for (int u = 0; u < W; ++u) {
      const std::size_t i = static_cast<std::size_t>(v) * W + u;
      if (!hits[i]) continue;
      const std::optional<Rgb8> colour = voxel_colour(grid.state(hits[i]->key));
      if (!colour) continue;  // the scene is older than the grid
      const Vec3d d = rays[i].dir_W.cast<double>();
      const Vec3d local = (eye + d * hits[i]->distance_m - grid.center_of(hits[i]->key)) / h;
      // The face entered is the axis where the hit lies farthest from the centre.
      int axis = 0;
      local.cwiseAbs().maxCoeff(&axis);
      Vec3d n = Vec3d::Zero();
      n[axis] = local[axis] >= 0.0 ? 1.0 : -1.0;
      if (hits[i]->distance_m <= 0.0f) n[axis] = d[axis] > 0.0 ? -1.0 : 1.0;  // from inside
      double shade = o.ambient + o.diffuse * std::max(0.0, n.dot(light));
      const double a = std::abs(local[(axis + 1) % 3]), b = std::abs(local[(axis + 2) % 3]);
      if (std::max(a, b) > edge) shade *= 0.65;
      const auto scale = [&](uint8_t c) {
        return static_cast<uint8_t>(std::clamp(std::lround(c * shade), 0L, 255L));
      };
      row[u] = cv::Vec3b(scale(colour->b), scale(colour->g), scale(colour->r));
    }
  }
  draw_overlays(image, cam, o);
  return image;
}

cv::Mat render_map(const VoxelGrid& grid, const MapRenderOptions& options) {
  options.validate();
  MapScene scene;
  scene.build(grid);
  return render_map(grid, scene, options);
}

cv::Mat render_map_png(const VoxelGrid& grid, const std::filesystem::path& path,
                       const MapRenderOptions& options) {
  cv::Mat image = render_map(grid, options);
  std::vector<uint8_t> png;
  if (!cv::imencode(".png", image, png))
    throw MapExportError(path.string() + ": PNG encoding failed");
  write_file_atomically(path, png);
  return image;
}

// --- files -------------------------------------------------------------------------

void write_file_atomically(const std::filesystem::path& path, std::span<const uint8_t> bytes) {
  try {
    write_file_atomic(path, bytes);
  } catch (const AtomicWriteError& e) {
    throw MapExportError(e.what());
  }
}

}  // namespace vsep::io
