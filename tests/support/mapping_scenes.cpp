#include "support/mapping_scenes.hpp"

#include <cmath>
#include <limits>
#include <numbers>

#include "vsep/kernels/dda.hpp"
#include "vsep/kernels/depth_integration.hpp"
#include "vsep/kernels/grid_accessor.hpp"

namespace vsep::test {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

/// Slab test: [t_in, t_out] of the ray in the box, t_in may be negative (origin inside).
bool slab(const Aabb& b, const Vec3d& o, const Vec3d& d, double& t_in, double& t_out) {
  t_in = -kInf;
  t_out = kInf;
  for (int a = 0; a < 3; ++a) {
    if (d[a] == 0.0) {
      if (o[a] < b.min[a] || o[a] > b.max[a]) return false;
      continue;
    }
    double t0 = (b.min[a] - o[a]) / d[a], t1 = (b.max[a] - o[a]) / d[a];
    if (t0 > t1) std::swap(t0, t1);
    t_in = std::max(t_in, t0);
    t_out = std::min(t_out, t1);
  }
  return t_in <= t_out;
}

}  // namespace

double BoxWorld::raycast(const Vec3d& origin, const Vec3d& dir) const {
  double best = kInf, t_in = 0, t_out = 0;
  if (slab(room, origin, dir, t_in, t_out) && t_out > 0.0) best = t_out;
  for (const Aabb& s : solids)
    if (slab(s, origin, dir, t_in, t_out) && t_in > 0.0) best = std::min(best, t_in);
  return best;
}

BoxWorld furnished_room() {
  BoxWorld w;
  w.room = {Vec3d(0, 0, 0), Vec3d(10, 6, 3)};
  w.solids = {
      {Vec3d(2.0, 1.0, 0.0), Vec3d(3.6, 2.0, 0.75)},  // table
      {Vec3d(6.3, 3.7, 0.0), Vec3d(6.7, 4.1, 3.0)},   // pillar
      {Vec3d(9.0, 0.0, 0.0), Vec3d(10.0, 0.6, 2.1)},  // cabinet in a corner
      {Vec3d(5.0, 0.0, 0.0), Vec3d(5.1, 3.5, 2.4)},   // thin partition wall
  };
  return w;
}

cv::Mat render_depth(const BoxWorld& world, const PinholeIntrinsics& K, const Pose& T_W_C) {
  cv::Mat depth(K.height, K.width, CV_32FC1);
  const Eigen::Matrix3d R = T_W_C.linear();
  const Vec3d o = T_W_C.translation();
  for (int v = 0; v < K.height; ++v) {
    auto* row = depth.ptr<float>(v);
    for (int u = 0; u < K.width; ++u) {
      const Vec3d ray_C = K.unproject(u, v);  // z = 1
      const double n = ray_C.norm();
      const double t = world.raycast(o, R * ray_C / n);
      row[u] = std::isfinite(t) ? static_cast<float>(t / n) : 0.0f;
    }
  }
  return depth;
}

PinholeIntrinsics paper_camera(double scale) {
  const PinholeIntrinsics full{704.58, 705.71, 639.5, 359.5, 1280, 720};
  return full.scaled(scale);
}

std::vector<Pose> survey_poses(const BoxWorld& world, int positions, int yaw_steps) {
  std::vector<Pose> poses;
  const Pose T_B_C = camera_mount(17.5 * std::numbers::pi / 180.0);
  const Vec3d lo = world.room.min, hi = world.room.max;
  for (int p = 0; p < positions; ++p) {
    // Along a line through the room, at 1.3 m height, clear of the furniture and the
    // partition (x = 1.8, 4.2, 6.6 m for three positions).
    const double f = (p + 0.3) / positions;
    const Vec3d c(lo.x() + 1.0 + f * (hi.x() - lo.x() - 2.0),
                  lo.y() + 0.35 * (hi.y() - lo.y()) + 0.9 * f, 1.3);
    for (int k = 0; k < yaw_steps; ++k) {
      const double yaw = 2.0 * std::numbers::pi * k / yaw_steps + 0.37 * p;
      poses.push_back(body_pose(State4{c, yaw}) * T_B_C);
    }
  }
  return poses;
}

GridConfig room_grid_config(const BoxWorld& world, double r) {
  GridConfig c;
  c.resolution_m = r;
  c.bounds = world.room;
  c.margin_m = 2 * r;
  return c;
}

std::vector<uint32_t> integrate_frames(VoxelGrid& grid, const BoxWorld& world,
                                       const PinholeIntrinsics& K, const std::vector<Pose>& poses) {
  IntegrationConfig ic;
  ic.max_range_m = 5.0;
  std::vector<uint32_t> last;
  for (const Pose& T : poses) {
    const auto result = integrate_depth(grid, render_depth(world, K, T), K, T, ic);
    last = result.blocks_changed;
  }
  return last;
}

double voxel_entry_distance(const VoxelGrid& grid, const VoxelKey& k, const Vec3d& origin,
                            const Vec3d& dir) {
  // The DDA also visits voxels the ray only touches at an edge or corner; there the slab
  // interval is empty up to rounding, so accept a hair of overlap.
  constexpr double kTouch = 1e-9;
  const double r = grid.resolution();
  double t_in = 0.0, t_out = kInf;
  for (int a = 0; a < 3; ++a) {
    const double lo = (&k.x)[a] * r, hi = lo + r;
    if (dir[a] == 0.0) {
      if (origin[a] < lo - kTouch || origin[a] > hi + kTouch) return kInf;
      continue;
    }
    double t0 = (lo - origin[a]) / dir[a], t1 = (hi - origin[a]) / dir[a];
    if (t0 > t1) std::swap(t0, t1);
    t_in = std::max(t_in, t0);
    t_out = std::min(t_out, t1);
  }
  return t_in <= t_out + kTouch ? t_in : kInf;
}

std::optional<MapHit> dda_first_hit(const VoxelGrid& grid, const Vec3d& origin, const Vec3d& dir,
                                    double t_max) {
  GridAccessor acc(grid);
  std::optional<VoxelKey> hit;
  traverse(origin, origin + t_max * dir, grid.inv_resolution(), [&](const VoxelKey& k) {
    if (!acc.is_occupied(k)) return true;
    hit = k;
    return false;
  });
  if (!hit) return std::nullopt;
  return MapHit{*hit, static_cast<float>(voxel_entry_distance(grid, *hit, origin, dir))};
}

void set_occupied(VoxelGrid& grid, const VoxelKey& k) {
  const uint32_t b = grid.get_or_allocate(block_of(k));
  grid.set_log_odds(b, local_index(k), grid.log_odds_max());
}

void set_occupied_box(VoxelGrid& grid, const VoxelKey& lo, const VoxelKey& hi) {
  for (int32_t z = lo.z; z <= hi.z; ++z)
    for (int32_t y = lo.y; y <= hi.y; ++y)
      for (int32_t x = lo.x; x <= hi.x; ++x)
        set_occupied(grid, VoxelKey{x, y, z});
}

}  // namespace vsep::test
