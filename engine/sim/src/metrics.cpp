#include "vsep/sim/metrics.hpp"

#include <tbb/enumerable_thread_specific.h>
#include <tbb/parallel_for.h>
#include <tsl/robin_map.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <deque>
#include <numbers>
#include <set>
#include <stdexcept>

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

namespace {

/// The lattice positions whose collision box is free and that connect to the start through
/// 6-neighbour steps whose midpoints are free too, in breadth-first order, with their cells.
struct Lattice {
  double spacing = 0.0;
  Vec3d origin = Vec3d::Zero();  // the start: cell (0, 0, 0)
  int x0 = 0, y0 = 0, z0 = 0, nx = 0, ny = 0, nz = 0;
  std::vector<Vec3d> positions;
  std::vector<std::array<int, 3>> cells;
  std::vector<int32_t> position_at;  // per cell of the lattice box: position index, or -1

  [[nodiscard]] std::size_t index(int i, int j, int k) const {
    return static_cast<std::size_t>(i - x0) +
           static_cast<std::size_t>(nx) *
               (static_cast<std::size_t>(j - y0) +
                static_cast<std::size_t>(ny) * static_cast<std::size_t>(k - z0));
  }
  [[nodiscard]] Vec3d at(int i, int j, int k) const {
    return {origin.x() + spacing * i, origin.y() + spacing * j, origin.z() + spacing * k};
  }
};

Lattice reachable_lattice(const sim::World& world, double spacing) {
  Lattice L;
  L.spacing = spacing;
  L.origin = world.start().position;
  const Aabb& b = world.bounds();
  auto range = [&](int a, double lo, double hi) {
    return std::pair<int, int>{static_cast<int>(std::ceil((lo - L.origin[a]) / spacing)),
                               static_cast<int>(std::floor((hi - L.origin[a]) / spacing))};
  };
  const std::pair<int, int> xs = range(0, b.min.x(), b.max.x());
  const std::pair<int, int> ys = range(1, b.min.y(), b.max.y());
  const std::pair<int, int> zs = range(2, b.min.z(), b.max.z());
  L.x0 = xs.first, L.y0 = ys.first, L.z0 = zs.first;
  L.nx = xs.second - xs.first + 1, L.ny = ys.second - ys.first + 1, L.nz = zs.second - zs.first + 1;
  const int x1 = xs.second, y1 = ys.second, z1 = zs.second;
  L.position_at.assign(static_cast<std::size_t>(L.nx) * static_cast<std::size_t>(L.ny) *
                           static_cast<std::size_t>(L.nz),
                       -1);
  std::deque<std::array<int, 3>> queue{{0, 0, 0}};
  L.position_at[L.index(0, 0, 0)] = 0;
  constexpr int kSteps[6][3] = {{1, 0, 0},  {-1, 0, 0}, {0, 1, 0},
                                {0, -1, 0}, {0, 0, 1},  {0, 0, -1}};
  while (!queue.empty()) {
    const auto [i, j, k] = queue.front();
    queue.pop_front();
    L.position_at[L.index(i, j, k)] = static_cast<int32_t>(L.positions.size());
    L.positions.push_back(L.at(i, j, k));
    L.cells.push_back({i, j, k});
    for (const auto& d : kSteps) {
      const int a = i + d[0], c = j + d[1], e = k + d[2];
      if (a < L.x0 || a > x1 || c < L.y0 || c > y1 || e < L.z0 || e > z1 ||
          L.position_at[L.index(a, c, e)] != -1)
        continue;
      if (!world.is_free(L.at(a, c, e)) || !world.is_free(0.5 * (L.at(i, j, k) + L.at(a, c, e))))
        continue;
      L.position_at[L.index(a, c, e)] = -2;  // queued
      queue.push_back({a, c, e});
    }
  }
  return L;
}

using KnownBits = std::array<uint64_t, kBlockVoxels / 64>;

[[nodiscard]] bool bit(const KnownBits& b, int i) {
  return (b[static_cast<std::size_t>(i >> 6)] >> (i & 63)) & 1u;
}

}  // namespace

std::vector<VoxelKey> observable_voxels(const sim::World& world, const MissionConfig& mission,
                                        const ObservableConfig& oc, ObservableStats* stats) {
  EngineConfig engine = mission.engine;
  engine.map.bounds = world.bounds();
  const ModuleConfigs modules = derive(engine);
  const GridConfig& gc = modules.perception.map;
  sim::CameraConfig cam = camera_config(mission);
  cam.render_scale = oc.render_scale;
  const sim::SimCamera camera(world, cam);
  const IntegrationConfig& ic = modules.perception.integration;
  const Lattice lattice = reachable_lattice(world, oc.spacing_m);
  const std::size_t n_pos = lattice.positions.size();
  if (oc.yaws < 1 || oc.yaws > 8)  // the views' yaws are kept as 8-bit masks
    throw std::invalid_argument("ObservableConfig.yaws: need 1 <= yaws <= 8");
  if (!(oc.spacing_m > 0.0) || !(oc.render_scale > 0.0))
    throw std::invalid_argument("ObservableConfig: spacing_m and render_scale must be > 0");
  const int yaws = oc.yaws;
  auto yaw_of = [&](int y) { return -std::numbers::pi + 2.0 * std::numbers::pi * y / yaws; };

  // Scans into one scratch grid per thread; a voxel is observable when any scan knows it, and
  // a union does not depend on the order, so the result is thread-count independent.
  tbb::enumerable_thread_specific<VoxelGrid> scratch([&] { return VoxelGrid(gc); });
  auto scan = [&](const std::vector<std::pair<uint32_t, int>>& views) {
    tbb::parallel_for(std::size_t{0}, views.size(), [&](std::size_t i) {
      VoxelGrid& grid = scratch.local();
      const State4 s{lattice.positions[views[i].first], yaw_of(views[i].second)};
      const Pose T = camera.T_W_C(s);
      const RenderedView v = camera.render(T);
      const IntegrationResult res = integrate_depth(grid, v.depth_m, camera.intrinsics(), T, ic);
      if (!res.ok())  // a rejected scan would leave the union short, silently
        throw std::runtime_error("observable_voxels: a lattice scan was rejected: " + res.message);
    });
  };
  ObservableStats st;
  st.views = n_pos * static_cast<std::size_t>(yaws);
  const VoxelGrid probe(gc);  // key arithmetic and bounds only
  auto collect = [&] {
    std::vector<VoxelKey> out;
    for (const VoxelGrid& grid : scratch)
      grid.for_each_known_voxel([&](const VoxelKey& k, VoxelState) {
        if (grid.in_bounds(k)) out.push_back(k);
      });
    std::sort(out.begin(), out.end());
    out.erase(std::unique(out.begin(), out.end()), out.end());
    return out;
  };

  if (oc.method == ObservableConfig::Method::kExhaustive || n_pos == 0) {
    std::vector<std::pair<uint32_t, int>> all;
    all.reserve(st.views);
    for (uint32_t p = 0; p < n_pos; ++p)
      for (int y = 0; y < yaws; ++y)
        all.emplace_back(p, y);
    scan(all);
    st.views_scanned = all.size();
    st.rounds = 1;
    if (stats) *stats = st;
    return collect();
  }

  // kFrontier. The views' frusta as integrate_depth sees them: the rendered image's pixel
  // centres (grown by a hair), the sensor range, the mount's pitch; one per yaw at the origin.
  const PinholeIntrinsics& K = camera.intrinsics();
  CameraModel model;
  model.fov_horizontal_rad =
      2.0 * std::atan(std::max(K.cx, K.width - 1 - K.cx) / K.fx) * (1.0 + 1e-6) + 1e-9;
  model.fov_vertical_rad =
      2.0 * std::atan(std::max(K.cy, K.height - 1 - K.cy) / K.fy) * (1.0 + 1e-6) + 1e-9;
  model.pitch_down_rad = cam.pitch_down_rad;
  model.max_range_m = ic.max_range_m;
  const Eigen::Matrix3d R_B_C = camera_mount(model.pitch_down_rad).linear();
  std::vector<Frustum> at_origin;
  for (int y = 0; y < yaws; ++y)
    at_origin.emplace_back(model, R_B_C, State4{Vec3d::Zero(), yaw_of(y)});

  const double r = gc.resolution_m;
  const double voxel_radius = 0.5 * std::sqrt(3.0) * r;
  const double block_radius = kBlockSide * voxel_radius;
  const uint8_t all_yaws = static_cast<uint8_t>((1u << yaws) - 1u);
  std::vector<uint8_t> scanned(n_pos, 0);
  std::vector<std::atomic<uint8_t>> wanted(n_pos);
  std::vector<std::pair<uint32_t, int>> views;
  const int per_block = std::max(1, oc.views_per_block);
  // The first round: a subsample of the positions in breadth-first order, each kept unless a
  // kept one lies within coarse_spacing_m (so every position has a kept one that near, in
  // every aisle), all yaws.
  {
    const double d = std::max(oc.coarse_spacing_m, lattice.spacing);
    const int cell = std::max(1, static_cast<int>(std::floor(d / lattice.spacing)));
    tsl::robin_map<VoxelKey, std::vector<uint32_t>, KeyHash> kept;  // by lattice cell / cell
    auto bucket = [&](const std::array<int, 3>& c) {
      auto div = [&](int a) { return a >= 0 ? a / cell : -((-a + cell - 1) / cell); };
      return VoxelKey{div(c[0]), div(c[1]), div(c[2])};
    };
    for (uint32_t p = 0; p < n_pos; ++p) {
      const VoxelKey b = bucket(lattice.cells[p]);
      bool near = false;
      for (int dz = -1; dz <= 1 && !near; ++dz)
        for (int dy = -1; dy <= 1 && !near; ++dy)
          for (int dx = -1; dx <= 1 && !near; ++dx) {
            const auto it = kept.find({b.x + dx, b.y + dy, b.z + dz});
            if (it == kept.end()) continue;
            for (const uint32_t q : it->second)
              near = near || (lattice.positions[q] - lattice.positions[p]).norm() < d;
          }
      if (near) continue;
      kept[b].push_back(p);
      for (int y = 0; y < yaws; ++y)
        views.emplace_back(p, y);
    }
  }
  tsl::robin_map<BlockKey, KnownBits, KeyHash> known;
  tsl::robin_map<BlockKey, std::vector<VoxelKey>, KeyHash> frontier_of;  // non-empty ones
  std::set<BlockKey> quiet;     // frontier unchanged since the block last nominated nothing
  std::set<VoxelKey> interior;  // unknown voxels found wholly inside a solid (they stay so)
  const Aabb& bounds = world.bounds();
  const double eps = 1e-6 * r;
  auto cube_of = [&](const VoxelKey& k) {
    const Vec3d lo(k.x * r, k.y * r, k.z * r);
    return Aabb{lo + Vec3d::Constant(eps), lo + Vec3d::Constant(r - eps)};
  };
  auto meets_bounds = [&](const Aabb& c) {
    return (c.max.array() > bounds.min.array()).all() && (c.min.array() < bounds.max.array()).all();
  };
  // Lattice offsets within reach of a frontier block, nearest first: a block nominates the
  // nearest positions that see it, at most views_per_block of them per round.
  std::vector<std::array<int, 3>> offsets;
  {
    const double reach = model.max_range_m + block_radius;
    const int n = static_cast<int>(std::ceil(reach / lattice.spacing)) + 1;
    const double lim = reach / lattice.spacing + std::sqrt(3.0);
    for (int k = -n; k <= n; ++k)
      for (int j = -n; j <= n; ++j)
        for (int i = -n; i <= n; ++i)
          if (i * i + j * j + k * k <= lim * lim) offsets.push_back({i, j, k});
    std::stable_sort(offsets.begin(), offsets.end(), [](const auto& a, const auto& b) {
      return a[0] * a[0] + a[1] * a[1] + a[2] * a[2] < b[0] * b[0] + b[1] * b[1] + b[2] * b[2];
    });
  }
  while (!views.empty()) {
    scan(views);
    for (const auto& [p, y] : views)
      scanned[p] |= static_cast<uint8_t>(1u << y);
    st.views_scanned += views.size();
    ++st.rounds;
    if (oc.progress) oc.progress(st);
    // The union of what the scans know, per block, and the blocks it grew in.
    std::set<BlockKey> changed;
    for (const VoxelGrid& grid : scratch)
      grid.for_each_block([&](const BlockKey& bk, const VoxelBlock& b) {
        KnownBits& u = known[bk];
        bool grew = false;
        for (std::size_t w = 0; w < u.size(); ++w) {
          grew = grew || (b.known[w] & ~u[w]) != 0;
          u[w] |= b.known[w];
        }
        if (grew) changed.insert(bk);
      });
    // Frontier voxels, per block, recomputed where the union grew and around it (a voxel's
    // membership depends on its 26 neighbours only).
    std::set<BlockKey> around;
    for (const BlockKey& bk : changed)
      for (int dz = -1; dz <= 1; ++dz)
        for (int dy = -1; dy <= 1; ++dy)
          for (int dx = -1; dx <= 1; ++dx)
            around.insert({bk.x + dx, bk.y + dy, bk.z + dz});
    const std::vector<BlockKey> blocks(around.begin(), around.end());
    std::vector<std::vector<VoxelKey>> frontier(blocks.size());
    tbb::enumerable_thread_specific<std::vector<VoxelKey>> new_interior;
    auto is_known = [&](const VoxelKey& k) {
      const auto it = known.find(block_of(k));
      return it != known.end() && bit(it->second, local_index(k));
    };
    tbb::parallel_for(std::size_t{0}, blocks.size(), [&](std::size_t bi) {
      const BlockKey& bk = blocks[bi];
      if (!probe.block_in_extent(bk)) return;
      // The known bits of the 27 blocks around (null: nothing known there).
      std::array<const KnownBits*, 27> nb{};
      for (int dz = -1; dz <= 1; ++dz)
        for (int dy = -1; dy <= 1; ++dy)
          for (int dx = -1; dx <= 1; ++dx) {
            const auto it = known.find({bk.x + dx, bk.y + dy, bk.z + dz});
            nb[static_cast<std::size_t>((dx + 1) + 3 * (dy + 1) + 9 * (dz + 1))] =
                it == known.end() ? nullptr : &it->second;
          }
      const KnownBits* self = nb[13];
      auto known_local = [&](int x, int y, int z) {  // local coordinates in [-1, 8]
        const int bx = x < 0   ? 0
                       : x > 7 ? 2
                               : 1,
                  by = y < 0   ? 0
                       : y > 7 ? 2
                               : 1,
                  bz = z < 0   ? 0
                       : z > 7 ? 2
                               : 1;
        const KnownBits* b = nb[static_cast<std::size_t>(bx + 3 * by + 9 * bz)];
        return b != nullptr && bit(*b, (x & 7) | ((y & 7) << 3) | ((z & 7) << 6));
      };
      for (int i = 0; i < kBlockVoxels; ++i) {
        if (self != nullptr && bit(*self, i)) continue;
        const int lx = i & 7, ly = (i >> 3) & 7, lz = i >> 6;
        bool next_to_known = false;
        for (int dz = -1; dz <= 1 && !next_to_known; ++dz)
          for (int dy = -1; dy <= 1 && !next_to_known; ++dy)
            for (int dx = -1; dx <= 1 && !next_to_known; ++dx)
              next_to_known = (dx | dy | dz) != 0 && known_local(lx + dx, ly + dy, lz + dz);
        if (!next_to_known) continue;
        const VoxelKey k = voxel_of(bk, i);
        if (!probe.in_extent(k)) continue;
        const Aabb cube = cube_of(k);  // shrunk by 1e-6 r
        if (!meets_bounds(cube) || interior.count(k)) continue;
        // The shrunk cube: a face lying on the voxel's boundary does not count as meeting it.
        // Rays that end on such a face mark this voxel or its neighbour by rounding alone;
        // chasing those would scan every view that sees the face (docs/kernels/
        // observable_volume.md), so the estimate may miss them.
        if (world.inside_solid(cube)) {
          new_interior.local().push_back(k);
          continue;
        }
        frontier[bi].push_back(k);
      }
    });
    for (const auto& v : new_interior)
      interior.insert(v.begin(), v.end());
    for (std::size_t bi = 0; bi < blocks.size(); ++bi) {
      quiet.erase(blocks[bi]);
      if (frontier[bi].empty())
        frontier_of.erase(blocks[bi]);
      else
        frontier_of[blocks[bi]] = std::move(frontier[bi]);
    }
    // The blocks that may nominate: a block whose frontier has not changed since it last
    // nominated nothing nominates nothing now (views are only ever removed from its choice).
    std::vector<std::pair<BlockKey, const std::vector<VoxelKey>*>> active;
    for (const auto& [bk, f] : frontier_of)
      if (!quiet.count(bk)) active.emplace_back(bk, &f);
    std::sort(active.begin(), active.end(),
              [](const auto& a, const auto& b) { return a.first < b.first; });
    std::vector<uint8_t> nominated_any(active.size(), 0);
    // The views that see a frontier voxel: from each frontier block, the lattice positions in
    // reach, their unscanned yaws whose frustum meets the block, then a voxel of it.
    for (auto& w : wanted)
      w.store(0, std::memory_order_relaxed);
    const double reach = model.max_range_m + block_radius;
    // Line of sight from p into the cube of v, sampled at its centre, its 8 corners and its 6
    // face centres, each seen when the segment meets no surface farther than 2 % of r from
    // it (a surface on the cube's face, as a seat top at a voxel boundary, ends rays that
    // mark v): a ray of a view at p can reach v only if some segment from p into the cube is
    // free of surfaces.
    const double sight_tolerance = 0.02 * r;
    auto sees_cube = [&](const Vec3d& p, const VoxelKey& v) {
      const Vec3d lo(v.x * r, v.y * r, v.z * r);
      auto seen = [&](double fx, double fy, double fz) {
        return world.scene().visible(p, lo + r * Vec3d(fx, fy, fz), sight_tolerance);
      };
      if (seen(0.5, 0.5, 0.5)) return true;
      for (int c = 0; c < 8; ++c)
        if (seen(c & 1, (c >> 1) & 1, (c >> 2) & 1)) return true;
      for (int a = 0; a < 3; ++a)
        for (int side = 0; side < 2; ++side) {
          Vec3d f = Vec3d::Constant(0.5);
          f[a] = side;
          if (seen(f.x(), f.y(), f.z())) return true;
        }
      return false;
    };
    tbb::parallel_for(std::size_t{0}, active.size(), [&](std::size_t bi) {
      const std::vector<VoxelKey>& f = *active[bi].second;
      const BlockKey& bk = active[bi].first;
      const Vec3d cb =
          (Vec3d(bk.x, bk.y, bk.z) * kBlockSide + Vec3d::Constant(0.5 * kBlockSide)) * r;
      const Vec3d base_f = (cb - lattice.origin) / lattice.spacing;
      const int bi0 = static_cast<int>(std::lround(base_f.x())),
                bj0 = static_cast<int>(std::lround(base_f.y())),
                bk0 = static_cast<int>(std::lround(base_f.z()));
      int nominated = 0;
      for (const std::array<int, 3>& d : offsets) {
        if (nominated >= per_block) break;
        const int i = bi0 + d[0], j = bj0 + d[1], k = bk0 + d[2];
        if (i < lattice.x0 || j < lattice.y0 || k < lattice.z0 || i >= lattice.x0 + lattice.nx ||
            j >= lattice.y0 + lattice.ny || k >= lattice.z0 + lattice.nz)
          continue;
        const int32_t p = lattice.position_at[lattice.index(i, j, k)];
        if (p < 0) continue;
        const auto up = static_cast<std::size_t>(p);
        const uint8_t open = static_cast<uint8_t>(all_yaws & ~scanned[up]);
        if (!open) continue;
        const Vec3d& pos = lattice.positions[up];
        if ((pos - cb).norm() > reach) continue;
        uint8_t in_view = 0;  // open yaws whose frustum meets the block
        for (int y = 0; y < yaws; ++y)
          if (((open >> y) & 1u) &&
              at_origin[static_cast<std::size_t>(y)].may_intersect_ball(cb - pos, block_radius))
            in_view = static_cast<uint8_t>(in_view | (1u << y));
        uint8_t add = 0;
        for (const VoxelKey& v : f) {
          if (add == in_view) break;
          const Vec3d c = center_of(v, r);
          uint8_t yaws_v = 0;
          for (int y = 0; y < yaws; ++y)
            if (((in_view & ~add) >> y) & 1u &&
                at_origin[static_cast<std::size_t>(y)].may_intersect_ball(c - pos, voxel_radius))
              yaws_v = static_cast<uint8_t>(yaws_v | (1u << y));
          if (yaws_v && sees_cube(pos, v)) add = static_cast<uint8_t>(add | yaws_v);
        }
        if (add) {
          // One yaw: of those that see a frontier voxel here, the one whose optical axis
          // points nearest the block's bearing.
          const double bearing = std::atan2(cb.y() - pos.y(), cb.x() - pos.x());
          int best = -1;
          double best_d = 0.0;
          for (int y = 0; y < yaws; ++y) {
            if (!((add >> y) & 1u)) continue;
            const double dd = std::abs(std::remainder(yaw_of(y) - bearing, 2.0 * std::numbers::pi));
            if (best < 0 || dd < best_d) best = y, best_d = dd;
          }
          wanted[up].fetch_or(static_cast<uint8_t>(1u << best), std::memory_order_relaxed);
          ++nominated;
        }
      }
      nominated_any[bi] = nominated > 0;
    });
    for (std::size_t bi = 0; bi < active.size(); ++bi)
      if (!nominated_any[bi]) quiet.insert(active[bi].first);
    // A position whose own voxel is unknown: every yaw left (the argument above needs the
    // first voxel of each ray known).
    views.clear();
    for (uint32_t p = 0; p < n_pos; ++p) {
      uint8_t w = wanted[p].load(std::memory_order_relaxed);
      if (scanned[p] != all_yaws && !is_known(probe.key_of(lattice.positions[p])))
        w = static_cast<uint8_t>(all_yaws & ~scanned[p]);
      for (int y = 0; y < yaws; ++y)
        if ((w >> y) & 1u) views.emplace_back(p, y);
    }
  }
  if (stats) *stats = st;
  return collect();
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
