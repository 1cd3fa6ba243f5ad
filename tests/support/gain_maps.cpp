#include "support/gain_maps.hpp"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <iomanip>
#include <limits>
#include <numbers>
#include <random>
#include <sstream>
#include <stdexcept>

#include "support/test_paths.hpp"
#include "vsep/kernels/depth_integration.hpp"

namespace vsep::test {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr double kSensorRangeM = 5.0;  // d_max^sensor, Table I

/// A rectangle on an axis-aligned surface: voxels whose centres lie within r of it become
/// salient (or inhibited).
struct Poster {
  int axis;        // normal axis of the surface
  double plane;    // its coordinate along that axis
  Vec3d min, max;  // extent (the normal axis component is ignored)
  SaliencyState state;
};

std::vector<Poster> posters() {
  return {
      {0, 10.1, Vec3d(0, 1.0, 0.8), Vec3d(0, 2.4, 2.2), SaliencyState::kSalient},    // east wall
      {1, 6.1, Vec3d(1.5, 0, 1.0), Vec3d(3.1, 0, 2.2), SaliencyState::kSalient},     // north wall
      {1, -0.1, Vec3d(6.6, 0, 0.9), Vec3d(8.0, 0, 2.1), SaliencyState::kSalient},    // south wall
      {0, -0.1, Vec3d(0, 3.8, 0.6), Vec3d(0, 5.4, 1.8), SaliencyState::kSalient},    // west wall
      {1, 3.75, Vec3d(4.2, 0, 1.0), Vec3d(5.8, 0, 2.0), SaliencyState::kInhibited},  // partition
  };
}

const Aabb kCrate{Vec3d(2.05, 1.05, -0.1), Vec3d(3.25, 2.25, 1.45)};  // salient on all faces

/// Slab test; entry parameter of the ray into the box, or +inf.
double entry(const Aabb& box, const Vec3d& o, const Vec3d& d) {
  double t_in = 0.0, t_out = kInf;
  for (int a = 0; a < 3; ++a) {
    if (d[a] == 0.0) {
      if (o[a] < box.min[a] || o[a] > box.max[a]) return kInf;
      continue;
    }
    double ta = (box.min[a] - o[a]) / d[a], tb = (box.max[a] - o[a]) / d[a];
    if (ta > tb) std::swap(ta, tb);
    t_in = std::max(t_in, ta);
    t_out = std::min(t_out, tb);
  }
  return t_in <= t_out ? t_in : kInf;
}

uint8_t saliency_value(const VoxelKey& k) {
  // 130..255, a fixed pattern so that the sum weighs voxels differently.
  const auto h = static_cast<uint32_t>(k.x * 7 + k.y * 13 + k.z * 29) % 126u;
  return static_cast<uint8_t>(130u + h);
}

bool near_poster(const Poster& p, const Vec3d& c, double r) {
  if (std::abs(c[p.axis] - p.plane) > r) return false;
  for (int a = 0; a < 3; ++a) {
    if (a == p.axis) continue;
    if (c[a] < p.min[a] || c[a] > p.max[a]) return false;
  }
  return true;
}

void assign_saliency(VoxelGrid& grid) {
  const double r = grid.resolution();
  const std::vector<Poster> ps = posters();
  const Aabb crate = kCrate.expanded(r);
  std::vector<VoxelKey> occupied;
  grid.for_each_known_voxel([&](const VoxelKey& k, VoxelState s) {
    if (is_occupied(s)) occupied.push_back(k);
  });
  std::sort(occupied.begin(), occupied.end());  // deterministic salient-index order
  for (const VoxelKey& k : occupied) {
    const Vec3d c = grid.center_of(k);
    SaliencyState state = SaliencyState::kNone;
    if (crate.contains(c)) state = SaliencyState::kSalient;
    for (const Poster& p : ps)
      if (near_poster(p, c, r)) state = p.state;
    if (state == SaliencyState::kNone) continue;
    const uint32_t b = *grid.block_index(block_of(k));
    grid.set_saliency(b, local_index(k), saliency_value(k), state, 0.0f);
  }
}

PinholeIntrinsics mapping_camera() {
  // Table I's camera (f_x, f_y = 704.58, 705.71 at 1280 x 720, principal point at the centre),
  // rendered at 1/8 scale.
  PinholeIntrinsics K{704.58, 705.71, 639.5, 359.5, 1280, 720};
  return K.scaled(1.0 / 8.0);
}

bool clear_of_solids(const BoxRoom& room, const Vec3d& p, double clearance) {
  for (const Aabb& s : room.solids)
    if (s.expanded(clearance).contains(p)) return false;
  return true;
}

}  // namespace

BoxRoom box_room() {
  BoxRoom room;
  room.bounds = {Vec3d(0, 0, 0), Vec3d(10, 6, 3)};
  room.interior = {Vec3d(-0.1, -0.1, -0.1), Vec3d(10.1, 6.1, 3.1)};
  room.solids = {
      kCrate,
      {Vec3d(6.45, 3.65, -0.1), Vec3d(7.25, 5.05, 0.85)},  // low box
      {Vec3d(4.95, -0.1, -0.1), Vec3d(5.15, 3.55, 3.1)},   // partition, stem of the T
      {Vec3d(3.95, 3.55, -0.1), Vec3d(6.15, 3.75, 3.1)},   // partition, bar of the T
      {Vec3d(8.05, 1.25, -0.1), Vec3d(8.45, 1.65, 3.1)},   // column
  };
  return room;
}

double cast_depth(const BoxRoom& room, const Vec3d& o, const Vec3d& d) {
  double t = kInf;
  for (int a = 0; a < 3; ++a) {  // leaving the interior box
    if (d[a] > 0.0) t = std::min(t, (room.interior.max[a] - o[a]) / d[a]);
    if (d[a] < 0.0) t = std::min(t, (room.interior.min[a] - o[a]) / d[a]);
  }
  for (const Aabb& s : room.solids)
    t = std::min(t, entry(s, o, d));
  return t;
}

std::vector<State4> mapping_poses(RoomCoverage coverage) {
  const BoxRoom room = box_room();
  std::vector<double> xs, ys, zs;
  int yaws = 0;
  if (coverage == RoomCoverage::kExplored) {
    xs = {1.0, 2.6, 4.2, 6.0, 7.6, 9.2};
    ys = {0.8, 2.9, 5.0};
    zs = {1.0, 2.2};
    yaws = 8;
  } else {
    xs = {1.0, 3.0};
    ys = {0.8, 2.9, 5.0};
    zs = {1.5};
    yaws = 6;
  }
  std::vector<State4> poses;
  for (const double z : zs)
    for (const double y : ys)
      for (const double x : xs) {
        const Vec3d p(x, y, z);
        if (!clear_of_solids(room, p, 0.3)) continue;
        for (int k = 0; k < yaws; ++k)
          poses.push_back({p, wrap_angle(2.0 * std::numbers::pi * k / yaws + 0.1)});
      }
  return poses;
}

VoxelGrid build_box_room_map(double resolution_m, RoomCoverage coverage) {
  const BoxRoom room = box_room();
  GridConfig gc;
  gc.resolution_m = resolution_m;
  gc.bounds = room.bounds;
  gc.margin_m = 0.6;
  VoxelGrid grid(gc);
  const PinholeIntrinsics K = mapping_camera();
  const CameraModel camera = CameraModel::table_i();
  IntegrationConfig ic;
  ic.max_range_m = kSensorRangeM;
  cv::Mat depth(K.height, K.width, CV_32FC1);
  for (const State4& xi : mapping_poses(coverage)) {
    const Pose T_W_C = body_pose(xi) * camera_mount(camera.pitch_down_rad);
    const Eigen::Matrix3d R = T_W_C.linear();
    for (int v = 0; v < K.height; ++v)
      for (int u = 0; u < K.width; ++u)
        depth.at<float>(v, u) =
            static_cast<float>(cast_depth(room, xi.position, R * K.unproject(u, v)));
    const IntegrationResult res = integrate_depth(grid, depth, K, T_W_C, ic);
    if (!res.ok())
      throw std::runtime_error("build_box_room_map: integrate_depth failed: " + res.message);
  }
  assign_saliency(grid);
  return grid;
}

std::string map_file_name(RoomCoverage coverage) {
  return coverage == RoomCoverage::kExplored ? "box_room_explored.vsepmap"
                                             : "box_room_half.vsepmap";
}

std::vector<std::filesystem::path> gain_test_map_paths() {
  std::vector<std::filesystem::path> paths;
  for (const auto coverage : {RoomCoverage::kExplored, RoomCoverage::kHalfExplored})
    paths.push_back(data_path("maps") / map_file_name(coverage));
  // The paper's environments, flown in the simulator (env_maps.hpp, gen_env_maps).
  for (const char* name : {"arena_half.vsepmap", "machine_shop_half.vsepmap"})
    paths.push_back(data_path("maps") / name);
  if (const char* extra = std::getenv("VSEP_GAIN_TEST_MAP"); extra != nullptr && *extra != '\0')
    paths.emplace_back(extra);
  return paths;
}

std::vector<State4> sample_free_viewpoints(const VoxelGrid& grid, std::size_t n, uint64_t seed) {
  const Aabb box = grid.bounds().expanded(-0.3);
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> ux(box.min.x(), box.max.x()), uy(box.min.y(), box.max.y()),
      uz(box.min.z(), box.max.z()), yaw(-std::numbers::pi, std::numbers::pi);
  std::vector<State4> out;
  const std::size_t max_tries = 10000 * (n + 1);
  for (std::size_t tries = 0; out.size() < n && tries < max_tries; ++tries) {
    const Vec3d p(ux(rng), uy(rng), uz(rng));
    const double psi = yaw(rng);
    const VoxelKey k = grid.key_of(p);
    bool free = grid.state(k) == VoxelState::kFree;
    for (int a = 0; a < 3 && free; ++a)
      for (const int s : {-1, 1}) {
        VoxelKey q = k;
        (&q.x)[a] += s;
        free = free && grid.state(q) == VoxelState::kFree;
      }
    if (free) out.push_back({p, psi});
  }
  if (out.size() < n)
    throw std::runtime_error("sample_free_viewpoints: too few free voxels in the map");
  return out;
}

std::vector<GoldenGain> golden_gains(const VoxelGrid& grid, const GainEvaluator& evaluator,
                                     std::size_t n, uint64_t seed) {
  std::vector<GoldenGain> rows;
  for (const State4& xi : sample_free_viewpoints(grid, n, seed))
    rows.push_back({xi, evaluator.exploration_counts(grid, xi),
                    evaluator.exploration_gain(grid, xi), evaluator.saliency_gain(grid, xi)});
  return rows;
}

void save_golden(const std::filesystem::path& path, const std::vector<GoldenGain>& rows) {
  std::ofstream f(path);
  if (!f) throw std::runtime_error("save_golden: cannot write " + path.string());
  f << "# x_m,y_m,z_m,yaw_rad,n_unknown,n_free,n_occupied,exploration_gain_m3,saliency_gain\n"
    << std::setprecision(17);
  for (const GoldenGain& g : rows)
    f << g.xi.position.x() << ',' << g.xi.position.y() << ',' << g.xi.position.z() << ','
      << g.xi.yaw_rad << ',' << g.counts.unknown << ',' << g.counts.free << ',' << g.counts.occupied
      << ',' << g.exploration_gain_m3 << ',' << g.saliency_gain << '\n';
  if (!f) throw std::runtime_error("save_golden: write failed for " + path.string());
}

std::vector<GoldenGain> load_golden(const std::filesystem::path& path) {
  std::ifstream f(path);
  if (!f) throw std::runtime_error("load_golden: cannot open " + path.string());
  std::vector<GoldenGain> rows;
  std::string line;
  for (int line_no = 1; std::getline(f, line); ++line_no) {
    if (line.empty() || line[0] == '#') continue;
    std::istringstream in(line);
    constexpr int kFields = 9;
    double v[kFields];
    char comma = 0;
    for (int i = 0; i < kFields; ++i) {
      if (i > 0 && (!(in >> comma) || comma != ','))
        throw std::runtime_error(path.string() + ":" + std::to_string(line_no) + ": expected ','");
      if (!(in >> v[i]))
        throw std::runtime_error(path.string() + ":" + std::to_string(line_no) +
                                 ": expected 9 numbers");
    }
    auto count = [&](double x) {
      if (x < 0.0 || x != std::floor(x))
        throw std::runtime_error(path.string() + ":" + std::to_string(line_no) +
                                 ": counts must be integers");
      return static_cast<uint32_t>(x);
    };
    rows.push_back(
        {{Vec3d(v[0], v[1], v[2]), v[3]}, {count(v[4]), count(v[5]), count(v[6])}, v[7], v[8]});
  }
  return rows;
}

GainConfig table_i_gain_config(double resolution_m) {
  GainConfig c;
  c.camera = CameraModel::table_i();
  c.resolution_m = resolution_m;
  return c;
}

}  // namespace vsep::test
