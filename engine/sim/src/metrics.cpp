#include "vsep/sim/metrics.hpp"

#include <tbb/enumerable_thread_specific.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <cmath>
#include <deque>
#include <numbers>
#include <set>

namespace vsep {

std::vector<VoxelKey> ground_truth_salient_voxels(const sim::World& world, double r) {
  const double inv_r = 1.0 / r;
  const double spacing = 0.25 * r;  // dense enough that every voxel a surface crosses gets a sample
  std::set<VoxelKey> keys;
  for (const WorldMesh& mesh : world.scene().meshes()) {
    if (!world.is_salient(mesh.object_id)) continue;
    for (const auto& t : mesh.triangles) {
      const Vec3d a = mesh.vertices_W[t[0]].cast<double>(),
                  b = mesh.vertices_W[t[1]].cast<double>(),
                  c = mesh.vertices_W[t[2]].cast<double>();
      const int n = std::max(
          1, static_cast<int>(std::ceil(std::max((b - a).norm(), (c - a).norm()) / spacing)));
      for (int i = 0; i <= n; ++i)
        for (int j = 0; i + j <= n; ++j) {
          const Vec3d p =
              a + (b - a) * (static_cast<double>(i) / n) + (c - a) * (static_cast<double>(j) / n);
          keys.insert(key_of(p, inv_r));
        }
    }
  }
  return {keys.begin(), keys.end()};
}

std::vector<uint32_t> count_views(const sim::World& world, std::span<const VoxelKey> voxels,
                                  double r, std::span<const State4> states,
                                  const CameraModel& camera) {
  const Eigen::Matrix3d R_B_C = camera_mount(camera.pitch_down_rad).linear();
  std::vector<Frustum> frusta;
  frusta.reserve(states.size());
  for (const State4& s : states)
    frusta.emplace_back(camera, R_B_C, s);
  const double tolerance = 0.5 * std::sqrt(3.0) * r;  // the surface lies within the voxel
  std::vector<uint32_t> nv(voxels.size(), 0);
  tbb::parallel_for(std::size_t{0}, voxels.size(), [&](std::size_t i) {
    const Vec3d c = center_of(voxels[i], r);
    uint32_t n = 0;
    for (const Frustum& f : frusta)
      if (f.contains(c) && world.scene().visible(f.origin(), c, tolerance)) ++n;
    nv[i] = n;
  });
  return nv;
}

std::vector<VoxelKey> reachable_voxels(const sim::World& world, const VoxelGrid& grid,
                                       const Vec3d& start) {
  const VoxelKey lo = grid.bounds_min_key(), hi = grid.bounds_max_key();
  const int nx = hi.x - lo.x + 1, ny = hi.y - lo.y + 1, nz = hi.z - lo.z + 1;
  auto index = [&](const VoxelKey& k) {
    return static_cast<std::size_t>(k.x - lo.x) +
           static_cast<std::size_t>(nx) *
               (static_cast<std::size_t>(k.y - lo.y) +
                static_cast<std::size_t>(ny) * static_cast<std::size_t>(k.z - lo.z));
  };
  std::vector<uint8_t> seen(
      static_cast<std::size_t>(nx) * static_cast<std::size_t>(ny) * static_cast<std::size_t>(nz),
      0);
  std::deque<VoxelKey> queue;
  const VoxelKey s = grid.key_of(start);
  if (!grid.in_bounds(s)) return {};
  seen[index(s)] = 1;
  queue.push_back(s);
  std::vector<VoxelKey> out;
  constexpr int kSteps[6][3] = {{1, 0, 0},  {-1, 0, 0}, {0, 1, 0},
                                {0, -1, 0}, {0, 0, 1},  {0, 0, -1}};
  while (!queue.empty()) {
    const VoxelKey k = queue.front();
    queue.pop_front();
    out.push_back(k);
    const Vec3d c = grid.center_of(k);
    for (const auto& d : kSteps) {
      const VoxelKey n{k.x + d[0], k.y + d[1], k.z + d[2]};
      if (!grid.in_bounds(n) || seen[index(n)]) continue;
      // A step is blocked when a surface lies between the two centres.
      if (!world.scene().visible(c, grid.center_of(n), 0.0)) continue;
      seen[index(n)] = 1;
      queue.push_back(n);
    }
  }
  std::sort(out.begin(), out.end());
  return out;
}

std::vector<VoxelKey> observable_voxels(const sim::World& world, const MissionConfig& mission,
                                        const ObservableConfig& oc) {
  EngineConfig engine = mission.engine;
  engine.map.bounds = world.bounds();
  const ModuleConfigs modules = derive(engine);
  const GridConfig& gc = modules.perception.map;
  sim::CameraConfig cam = camera_config(mission);
  cam.render_scale = oc.render_scale;
  const sim::SimCamera camera(world, cam);
  // Collision-free lattice positions connected to the start (6-neighbour steps whose
  // midpoint is free too).
  const Aabb& b = world.bounds();
  const Vec3d origin = world.start().position;
  auto lattice = [&](int a, double lo, double hi) {
    return std::pair<int, int>{static_cast<int>(std::ceil((lo - origin[a]) / oc.spacing_m)),
                               static_cast<int>(std::floor((hi - origin[a]) / oc.spacing_m))};
  };
  // (Plain ints, not structured bindings, which clang 14 cannot capture in the lambdas below.)
  const std::pair<int, int> xs = lattice(0, b.min.x(), b.max.x());
  const std::pair<int, int> ys = lattice(1, b.min.y(), b.max.y());
  const std::pair<int, int> zs = lattice(2, b.min.z(), b.max.z());
  const int x0 = xs.first, x1 = xs.second, y0 = ys.first, y1 = ys.second, z0 = zs.first,
            z1 = zs.second;
  const int nx = x1 - x0 + 1, ny = y1 - y0 + 1, nz = z1 - z0 + 1;
  auto pos = [&](int i, int j, int k) -> Vec3d {
    return {origin.x() + oc.spacing_m * i, origin.y() + oc.spacing_m * j,
            origin.z() + oc.spacing_m * k};
  };
  auto idx = [&](int i, int j, int k) {
    return static_cast<std::size_t>((i - x0) + nx * ((j - y0) + ny * (k - z0)));
  };
  std::vector<uint8_t> seen(static_cast<std::size_t>(nx * ny * nz), 0);
  std::deque<std::array<int, 3>> queue{{0, 0, 0}};
  seen[idx(0, 0, 0)] = 1;
  std::vector<Vec3d> free_positions;
  constexpr int kSteps[6][3] = {{1, 0, 0},  {-1, 0, 0}, {0, 1, 0},
                                {0, -1, 0}, {0, 0, 1},  {0, 0, -1}};
  while (!queue.empty()) {
    const auto [i, j, k] = queue.front();
    queue.pop_front();
    free_positions.push_back(pos(i, j, k));
    for (const auto& d : kSteps) {
      const int a = i + d[0], c = j + d[1], e = k + d[2];
      if (a < x0 || a > x1 || c < y0 || c > y1 || e < z0 || e > z1 || seen[idx(a, c, e)]) continue;
      if (!world.is_free(pos(a, c, e)) || !world.is_free(0.5 * (pos(i, j, k) + pos(a, c, e))))
        continue;
      seen[idx(a, c, e)] = 1;
      queue.push_back({a, c, e});
    }
  }
  // Scans in parallel into one scratch grid per thread; a voxel is observable when any scan
  // knows it, and a union does not depend on the order, so the result is thread-count
  // independent.
  const IntegrationConfig& ic = modules.perception.integration;
  tbb::enumerable_thread_specific<VoxelGrid> scratch([&] { return VoxelGrid(gc); });
  tbb::parallel_for(std::size_t{0}, free_positions.size(), [&](std::size_t i) {
    VoxelGrid& grid = scratch.local();
    for (int y = 0; y < oc.yaws; ++y) {
      const State4 s{free_positions[i], -std::numbers::pi + 2.0 * std::numbers::pi * y / oc.yaws};
      const Pose T = camera.T_W_C(s);
      const RenderedView v = camera.render(T);
      (void)integrate_depth(grid, v.depth_m, camera.intrinsics(), T, ic);
    }
  });
  std::vector<VoxelKey> out;
  for (const VoxelGrid& grid : scratch)
    grid.for_each_known_voxel([&](const VoxelKey& k, VoxelState) {
      if (grid.in_bounds(k)) out.push_back(k);
    });
  std::sort(out.begin(), out.end());
  out.erase(std::unique(out.begin(), out.end()), out.end());
  return out;
}

LabelQuality label_quality(const VoxelGrid& map, std::span<const VoxelKey> gt_keys,
                           std::span<const uint32_t> nv) {
  std::vector<VoxelKey> ever;  // ever labelled salient (now salient, inhibited, or normal again)
  map.for_each_block([&](const BlockKey& bk, const VoxelBlock& b) {
    for (int i = 0; i < kBlockVoxels; ++i) {
      const SaliencyState s = b.saliency_state[static_cast<std::size_t>(i)];
      if (s == SaliencyState::kSalient || s == SaliencyState::kInhibited ||
          (s == SaliencyState::kNormal &&
           !std::isnan(b.salient_since[static_cast<std::size_t>(i)])))
        ever.push_back(voxel_of(bk, i));
    }
  });
  std::sort(ever.begin(), ever.end());
  LabelQuality q;
  q.labelled = ever.size();
  const auto in = [](std::span<const VoxelKey> sorted, const VoxelKey& k) {
    return std::binary_search(sorted.begin(), sorted.end(), k);
  };
  for (const VoxelKey& k : ever) {
    bool near = false;
    for (int dz = -1; dz <= 1 && !near; ++dz)
      for (int dy = -1; dy <= 1 && !near; ++dy)
        for (int dx = -1; dx <= 1 && !near; ++dx)
          near = in(gt_keys, {k.x + dx, k.y + dy, k.z + dz});
    q.labelled_on_salient += near ? 1 : 0;
  }
  std::size_t seen = 0;
  for (std::size_t i = 0; i < gt_keys.size(); ++i) {
    const bool hit = in(ever, gt_keys[i]);
    q.gt_labelled += hit ? 1 : 0;
    if (i < nv.size() && nv[i] > 0) {
      ++seen;
      q.gt_seen_labelled += hit ? 1 : 0;
    }
  }
  const auto ratio = [](std::size_t a, std::size_t b) {
    return b == 0 ? 0.0 : static_cast<double>(a) / static_cast<double>(b);
  };
  q.precision = ratio(q.labelled_on_salient, ever.size());
  q.recall = ratio(q.gt_labelled, gt_keys.size());
  q.recall_seen = ratio(q.gt_seen_labelled, seen);
  return q;
}

MissionMetrics compute_metrics(const sim::World& world, const MissionResult& mission,
                               const CameraModel& camera, std::span<const VoxelKey> observable) {
  MissionMetrics m;
  const VoxelGrid& map = *mission.map;
  const double r = map.resolution();
  std::vector<State4> states;
  for (const FrameRecord& f : mission.frames)
    if (f.status == FrameStatus::kOk) {
      states.push_back(f.state);
      m.exploration_phase_frames += f.stamp_s <= mission.exploration_phase_s ? 1 : 0;
    }
  m.camera_frames = states.size();

  m.gt_keys = ground_truth_salient_voxels(world, r);
  // Counted per phase (the frames are in time order, so the exploration phase is a prefix)
  // and added up, so that no frame is tested twice.
  const std::span<const State4> all(states);
  const std::vector<uint32_t> nv_e =
      count_views(world, m.gt_keys, r, all.first(m.exploration_phase_frames), camera);
  m.nv = count_views(world, m.gt_keys, r, all.subspan(m.exploration_phase_frames), camera);
  m.gt_salient_voxels = m.gt_keys.size();
  double sum = 0.0, sum_e = 0.0;
  for (std::size_t i = 0; i < m.nv.size(); ++i) {
    m.nv[i] += nv_e[i];
    sum += m.nv[i];
    sum_e += nv_e[i];
    m.gt_salient_voxels_seen += m.nv[i] > 0 ? 1 : 0;
  }
  m.nv_mean = m.nv.empty() ? 0.0 : sum / static_cast<double>(m.nv.size());
  m.nv_per_frame_pct =
      m.camera_frames == 0 ? 0.0 : 100.0 * m.nv_mean / static_cast<double>(m.camera_frames);
  {
    const double n_gt = std::max<double>(1.0, static_cast<double>(m.nv.size()));
    const auto frames_e = static_cast<double>(m.exploration_phase_frames);
    const auto frames_s = static_cast<double>(m.camera_frames - m.exploration_phase_frames);
    m.nv_per_frame_pct_exploration_phase = frames_e == 0.0 ? 0.0 : 100.0 * sum_e / n_gt / frames_e;
    if (frames_s > 0.0)
      m.nv_per_frame_pct_saliency_driven_phase = 100.0 * (sum - sum_e) / n_gt / frames_s;
  }

  std::vector<VoxelKey> labelled;
  map.for_each_known_voxel([&](const VoxelKey& k, VoxelState s) {
    if (s == VoxelState::kOccupiedSalient || s == VoxelState::kOccupiedInhibited)
      labelled.push_back(k);
  });
  std::sort(labelled.begin(), labelled.end());
  m.map_salient_voxels = labelled.size();
  const std::vector<uint32_t> nv_map = count_views(world, labelled, r, states, camera);
  double sum_map = 0.0;
  for (const uint32_t n : nv_map)
    sum_map += n;
  m.nv_mean_map_salient = nv_map.empty() ? 0.0 : sum_map / static_cast<double>(nv_map.size());
  m.nv_per_frame_pct_map_salient =
      m.camera_frames == 0 ? 0.0
                           : 100.0 * m.nv_mean_map_salient / static_cast<double>(m.camera_frames);

  m.labels = label_quality(map, m.gt_keys, m.nv);

  m.mission_time_s = mission.mission_time_s;
  m.explored_fraction = map.explored_fraction();
  const std::vector<VoxelKey> reachable = reachable_voxels(world, map, world.start().position);
  std::size_t known = 0;
  for (const VoxelKey& k : reachable)
    known += map.state(k) != VoxelState::kUnknown ? 1 : 0;
  m.explored_reachable =
      reachable.empty() ? 0.0 : static_cast<double>(known) / static_cast<double>(reachable.size());
  std::size_t known_observable = 0;
  for (const VoxelKey& k : observable)
    known_observable += map.state(k) != VoxelState::kUnknown ? 1 : 0;
  m.explored_observable = observable.empty() ? 0.0
                                             : static_cast<double>(known_observable) /
                                                   static_cast<double>(observable.size());
  m.path_length_m = mission.path_length_m;

  std::vector<double> t;
  for (const IterationRecord& it : mission.iterations)
    t.push_back(it.timings.total_ms);
  m.iterations = t.size();
  if (!t.empty()) {
    double s = 0.0;
    for (const double x : t)
      s += x;
    m.planning_ms.mean_ms = s / static_cast<double>(t.size());
    std::vector<double> sorted = t;
    std::sort(sorted.begin(), sorted.end());
    m.planning_ms.p95_ms = sorted[std::min(
        sorted.size() - 1,
        static_cast<std::size_t>(std::ceil(0.95 * static_cast<double>(sorted.size()))) - 1)];
    m.planning_ms.max_ms = sorted.back();
  }
  m.exploration_phase_s = mission.exploration_phase_s;
  m.saliency_driven_phase_s = mission.saliency_driven_phase_s;
  m.sim_over_wall = mission.wall_time_s > 0.0 ? mission.mission_time_s / mission.wall_time_s : 0.0;
  return m;
}

}  // namespace vsep
