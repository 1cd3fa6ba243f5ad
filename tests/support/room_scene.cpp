#include "support/room_scene.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>

namespace vsep::test {
namespace {

constexpr double kDeg = std::numbers::pi / 180.0;

/// Entry parameter of the ray into box b (slab method), or nullopt if it misses.
std::optional<double> ray_box(const Vec3d& o, const Vec3d& d, const Aabb& b) {
  double t0 = 0.0, t1 = std::numeric_limits<double>::infinity();
  for (int a = 0; a < 3; ++a) {
    if (d[a] == 0.0) {
      if (o[a] < b.min[a] || o[a] > b.max[a]) return std::nullopt;
      continue;
    }
    double ta = (b.min[a] - o[a]) / d[a], tb = (b.max[a] - o[a]) / d[a];
    if (ta > tb) std::swap(ta, tb);
    t0 = std::max(t0, ta);
    t1 = std::min(t1, tb);
    if (t0 > t1) return std::nullopt;
  }
  return t0;
}

Aabb box(double x0, double y0, double z0, double x1, double y1, double z1) {
  return {Vec3d(x0, y0, z0), Vec3d(x1, y1, z1)};
}

Pose camera_at(double x, double y, double z, double yaw_deg, double pitch_down_deg) {
  return body_pose(State4{Vec3d(x, y, z), yaw_deg * kDeg}) * camera_mount(pitch_down_deg * kDeg);
}

}  // namespace

std::optional<double> BoxScene::cast(const Vec3d& origin, const Vec3d& dir) const {
  std::optional<double> best;
  for (const Aabb& b : boxes) {
    const auto t = ray_box(origin, dir, b);
    if (t && (!best || *t < *best)) best = t;
  }
  return best;
}

bool BoxScene::solid(const Vec3d& p) const {
  return std::any_of(boxes.begin(), boxes.end(), [&](const Aabb& b) { return b.contains(p); });
}

BoxScene demo_room() {
  BoxScene s;
  s.bounds = box(0, 0, 0, 8, 6, 3);
  auto& b = s.boxes;
  b.push_back(box(-0.4, -0.4, -0.3, 8.4, 6.4, 0.1));  // floor
  b.push_back(box(-0.4, -0.4, 2.9, 8.4, 6.4, 3.3));   // ceiling
  b.push_back(box(-0.3, -0.4, 0.1, 0.1, 6.4, 2.9));   // wall x = 0.1
  b.push_back(box(-0.4, -0.3, 0.1, 8.4, 0.1, 2.9));   // wall y = 0.1
  // wall x = 7.9 with a window y in [2.2, 3.8], z in [1.0, 2.0]
  b.push_back(box(7.9, -0.4, 0.1, 8.3, 2.2, 2.9));
  b.push_back(box(7.9, 3.8, 0.1, 8.3, 6.4, 2.9));
  b.push_back(box(7.9, 2.2, 0.1, 8.3, 3.8, 1.0));
  b.push_back(box(7.9, 2.2, 2.0, 8.3, 3.8, 2.9));
  // wall y = 5.9 with a door x in [1.0, 2.0], z up to 2.1
  b.push_back(box(-0.4, 5.9, 0.1, 1.0, 6.3, 2.9));
  b.push_back(box(2.0, 5.9, 0.1, 8.4, 6.3, 2.9));
  b.push_back(box(1.0, 5.9, 2.1, 2.0, 6.3, 2.9));
  // furniture
  b.push_back(box(2.0, 1.5, 0.1, 3.2, 2.3, 0.85));  // table
  b.push_back(box(6.0, 4.8, 0.1, 7.9, 5.9, 2.0));   // cabinet
  b.push_back(box(4.5, 1.0, 0.1, 5.3, 1.8, 0.9));   // crate
  b.push_back(box(4.7, 1.2, 0.9, 5.1, 1.6, 1.3));   // smaller crate on top
  b.push_back(box(3.9, 3.5, 0.1, 4.3, 3.9, 2.9));   // pillar
  b.push_back(box(1.0, 4.0, 0.0, 1.6, 4.6, 0.6));   // block with faces on voxel boundaries
  return s;
}

std::vector<Pose> demo_room_poses() {
  return {camera_at(1.0, 1.0, 1.4, 35, 15),   camera_at(7.0, 1.0, 1.3, 135, 15),
          camera_at(6.5, 4.0, 1.5, -150, 10), camera_at(1.0, 5.0, 1.2, -45, 15),
          camera_at(4.0, 3.0, 1.5, 0, 5),     camera_at(4.0, 2.5, 1.6, 90, 10),
          camera_at(0.6, 3.0, 1.4, 0, 15),    camera_at(5.5, 3.2, 2.0, 180, 25)};
}

PinholeIntrinsics bench_camera() {
  return {460.0, 460.0, 375.5, 239.5, 752, 480};
}

Pose bench_pose() {
  return camera_at(0.6, 3.0, 1.4, 0, 15);
}

cv::Mat render_depth(const BoxScene& scene, const PinholeIntrinsics& K, const Pose& T_W_C,
                     double max_depth_m) {
  cv::Mat depth(K.height, K.width, CV_32FC1);
  const Eigen::Matrix3d R = T_W_C.linear();
  const Vec3d o = T_W_C.translation();
  for (int v = 0; v < K.height; ++v) {
    auto* row = depth.ptr<float>(v);
    for (int u = 0; u < K.width; ++u) {
      // dir has unit z in the camera frame, so the ray parameter is the z-depth.
      const auto t = scene.cast(o, R * K.unproject(u, v));
      row[u] = (t && *t <= max_depth_m) ? static_cast<float>(*t) : 0.0f;
    }
  }
  return depth;
}

std::vector<Vec3d> unproject_depth(const cv::Mat& depth_m, const PinholeIntrinsics& K,
                                   const Pose& T_W_C) {
  std::vector<Vec3d> points;
  const Eigen::Matrix3d R = T_W_C.linear();
  const Vec3d o = T_W_C.translation();
  for (int v = 0; v < depth_m.rows; ++v) {
    const auto* row = depth_m.ptr<float>(v);
    for (int u = 0; u < depth_m.cols; ++u) {
      const double z = row[u];
      if (!(z > 0.0) || !std::isfinite(z)) continue;
      const Vec3d p_C = K.unproject(u, v) * z;
      points.push_back(o + R * p_C);
    }
  }
  return points;
}

}  // namespace vsep::test
