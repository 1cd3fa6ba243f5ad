#include "vsep/kernels/map_scene.hpp"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <cassert>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <utility>

#include "vsep/kernels/detail/embree_device.hpp"
#include "vsep/kernels/detail/map_scene_backend.hpp"

namespace vsep {

namespace detail {

OccMask occupancy_mask(const VoxelGrid& grid, const VoxelBlock& block) {
  OccMask m{};
  if (block.occupied_count == 0) return m;
  const float lo_occ = grid.log_odds_occupied();
  for (int w = 0; w < kBlockSide; ++w) {
    const uint64_t known = block.known[static_cast<std::size_t>(w)];
    if (known == 0) continue;
    uint64_t bits = 0;
    for (int b = 0; b < 64; ++b) {
      const bool occ = block.log_odds[static_cast<std::size_t>(w * 64 + b)] >= lo_occ;
      bits |= static_cast<uint64_t>(occ) << b;
    }
    m[static_cast<std::size_t>(w)] = bits & known;
  }
  return m;
}

}  // namespace detail

namespace {

using detail::OccMask;

constexpr std::size_t kStreamChunk = 64;     // rays per rtcIntersect1M call
constexpr std::size_t kParallelGrain = 256;  // rays per TBB task
// A voxel entered within this fraction of r of the target's entry point ties with it.
constexpr double kOcclusionTieFraction = 1e-3;

/// The layer of `m` on face d (see detail::kFaceDirs), as bits in a fixed layout.
uint64_t face_layer(const OccMask& m, int d) {
  constexpr uint64_t kX0 = 0x0101010101010101ULL, kY0 = 0xFFULL;
  uint64_t out = 0;
  switch (d) {
    case 0:
    case 1:
      for (int z = 0; z < kBlockSide; ++z)
        out |= ((m[static_cast<std::size_t>(z)] >> (d == 0 ? 0 : 7)) & kX0) << z;
      return out;
    case 2:
    case 3:
      for (int z = 0; z < kBlockSide; ++z)
        out |= ((m[static_cast<std::size_t>(z)] >> (d == 2 ? 0 : 56)) & kY0) << (8 * z);
      return out;
    case 4:
      return m[0];
    default:
      return m[kBlockSide - 1];
  }
}

RTCRayHit make_rayhit(const MapRay& r) {
  RTCRayHit rh;
  rh.ray.org_x = r.origin_W.x();
  rh.ray.org_y = r.origin_W.y();
  rh.ray.org_z = r.origin_W.z();
  rh.ray.tnear = 0.0f;
  rh.ray.dir_x = r.dir_W.x();
  rh.ray.dir_y = r.dir_W.y();
  rh.ray.dir_z = r.dir_W.z();
  rh.ray.time = 0.0f;
  rh.ray.tfar = r.t_max_m;
  rh.ray.mask = ~0u;
  rh.ray.id = 0;
  rh.ray.flags = 0;
  rh.hit.geomID = RTC_INVALID_GEOMETRY_ID;
  rh.hit.primID = RTC_INVALID_GEOMETRY_ID;
  rh.hit.instID[0] = RTC_INVALID_GEOMETRY_ID;
  return rh;
}

}  // namespace

struct MapScene::Impl {
  MapSceneConfig config;
  EmbreeDevice device;
  std::unique_ptr<detail::SceneBackend> backend;
  detail::SlotTable table;
  uint64_t grid_generation = ~uint64_t{0};
  std::size_t occupied_voxels = 0;
  std::size_t last_rebuilt = 0;

  MapSceneBackendFactory make_backend;

  Impl(const MapSceneConfig& c, MapSceneBackendFactory factory)
      : config(c), device(c.embree_config), make_backend(std::move(factory)) {
    reset();
  }

  void reset() {
    backend = make_backend ? make_backend(device.handle(), config.fast_build)
                           : detail::make_voxel_boxes(device.handle(), config.fast_build);
    if (!backend) throw std::invalid_argument("MapScene: the backend factory returned none");
    table = {};
    occupied_voxels = 0;
    backend->commit();
    device.throw_if_error("MapScene");
  }

  void grow(const VoxelGrid& grid) {
    const std::size_t n = grid.num_blocks();
    if (table.keys.size() >= n) return;
    const std::size_t old = table.keys.size();
    table.keys.resize(n);
    table.masks.resize(n, OccMask{});
    for (std::size_t s = old; s < n; ++s)
      table.keys[s] = grid.block_key(static_cast<uint32_t>(s));
    backend->resize(n);
  }

  static std::size_t popcount(const OccMask& m) {
    std::size_t c = 0;
    for (const uint64_t w : m)
      c += static_cast<std::size_t>(__builtin_popcountll(w));
    return c;
  }

  void build(const VoxelGrid& grid) {
    reset();
    table.resolution = grid.resolution();
    grid_generation = grid.generation();
    grow(grid);
    const std::size_t n = table.keys.size();
    tbb::parallel_for(tbb::blocked_range<std::size_t>(0, n, 16), [&](const auto& range) {
      for (std::size_t s = range.begin(); s < range.end(); ++s)
        table.masks[s] = detail::occupancy_mask(grid, grid.block(static_cast<uint32_t>(s)));
    });
    std::vector<uint32_t> slots;
    for (std::size_t s = 0; s < n; ++s) {
      if (detail::mask_empty(table.masks[s])) continue;
      slots.push_back(static_cast<uint32_t>(s));
      occupied_voxels += popcount(table.masks[s]);
    }
    backend->rebuild(grid, table, slots);
    backend->commit();
    last_rebuilt = slots.size();
    device.throw_if_error("MapScene::build");
  }

  void update(const VoxelGrid& grid, std::span<const uint32_t> changed) {
    if (grid.generation() != grid_generation || grid.resolution() != table.resolution) {
      build(grid);
      return;
    }
    grow(grid);
    std::vector<uint32_t> rebuild;
    rebuild.reserve(changed.size() * 2);
    const bool neighbours = backend->rebuilds_neighbours();
    for (const uint32_t s : changed) {
      assert(s < table.keys.size());
      const OccMask m = detail::occupancy_mask(grid, grid.block(s));
      const OccMask& old = table.masks[s];
      if (m == old) continue;
      occupied_voxels = occupied_voxels + popcount(m) - popcount(old);
      rebuild.push_back(s);
      if (neighbours) {
        // The exposed faces of a neighbour depend on this block's layer facing it.
        const BlockKey k = table.keys[s];
        for (int d = 0; d < 6; ++d) {
          if (face_layer(m, d) == face_layer(old, d)) continue;
          const auto& dir = detail::kFaceDirs[static_cast<std::size_t>(d)];
          const auto nb = grid.block_index(BlockKey{k.x + dir[0], k.y + dir[1], k.z + dir[2]});
          if (nb && *nb < table.keys.size()) rebuild.push_back(*nb);
        }
      }
      table.masks[s] = m;
    }
    std::sort(rebuild.begin(), rebuild.end());
    rebuild.erase(std::unique(rebuild.begin(), rebuild.end()), rebuild.end());
    last_rebuilt = rebuild.size();
    if (rebuild.empty()) return;
    backend->rebuild(grid, table, rebuild);
    backend->commit();
    device.throw_if_error("MapScene::update");
  }

  std::optional<MapHit> decode(const RTCRayHit& rh) const {
    if (rh.hit.geomID == RTC_INVALID_GEOMETRY_ID) return std::nullopt;
    return MapHit{backend->decode(table, rh.hit), rh.ray.tfar};
  }

  void intersect_stream(std::span<const MapRay> rays, std::span<std::optional<MapHit>> out) const {
    assert(rays.size() == out.size());
    alignas(16) std::array<RTCRayHit, kStreamChunk> buf;
    RTCIntersectContext ctx;
    rtcInitIntersectContext(&ctx);
    for (std::size_t i = 0; i < rays.size(); i += kStreamChunk) {
      const std::size_t m = std::min(kStreamChunk, rays.size() - i);
      for (std::size_t j = 0; j < m; ++j)
        buf[j] = make_rayhit(rays[i + j]);
      rtcIntersect1M(backend->scene(), &ctx, buf.data(), static_cast<unsigned>(m),
                     sizeof(RTCRayHit));
      for (std::size_t j = 0; j < m; ++j)
        out[i + j] = decode(buf[j]);
    }
  }

  /// The occlusion ray from `from` to where it enters the voxel containing `to`, or
  /// nullopt when nothing can occlude (from inside the target voxel, or from == to).
  std::optional<RTCRay> occlusion_ray(const Vec3d& from, const Vec3d& to) const {
    if (table.resolution <= 0.0) return std::nullopt;  // never built: nothing occludes
    const Vec3f o = from.cast<float>();
    const Vec3d od = o.cast<double>();
    const Vec3d diff = to - od;
    const double len = diff.norm();
    if (!(len > 0.0)) return std::nullopt;
    const Vec3f df = (diff / len).cast<float>();
    const Vec3d d = df.cast<double>();
    const double r = table.resolution;
    const VoxelKey k = key_of(to, 1.0 / r);
    double t0 = 0.0, t1 = std::numeric_limits<double>::infinity();
    for (int a = 0; a < 3; ++a) {
      const double lo = (&k.x)[a] * r, hi = lo + r;
      if (d[a] == 0.0) continue;  // the segment runs in the slab: no constraint
      double ta = (lo - od[a]) / d[a], tb = (hi - od[a]) / d[a];
      if (ta > tb) std::swap(ta, tb);
      t0 = std::max(t0, ta);
      t1 = std::min(t1, tb);
    }
    if (t0 > t1) t0 = len;  // rounding: the ray grazes the target; stop at `to`
    const double t_stop = std::min(t0, len) - kOcclusionTieFraction * r;
    if (t_stop <= 0.0) return std::nullopt;
    RTCRay ray;
    ray.org_x = o.x();
    ray.org_y = o.y();
    ray.org_z = o.z();
    ray.tnear = 0.0f;
    ray.dir_x = df.x();
    ray.dir_y = df.y();
    ray.dir_z = df.z();
    ray.time = 0.0f;
    ray.tfar = static_cast<float>(t_stop);
    ray.mask = ~0u;
    ray.id = 0;
    ray.flags = 0;
    return ray;
  }

  void occluded_stream(const Vec3d& from, std::span<const Vec3d> targets,
                       std::span<uint8_t> out) const {
    assert(targets.size() == out.size());
    alignas(16) std::array<RTCRay, kStreamChunk> buf;
    std::array<std::size_t, kStreamChunk> index;
    RTCIntersectContext ctx;
    rtcInitIntersectContext(&ctx);
    for (std::size_t i = 0; i < targets.size(); i += kStreamChunk) {
      const std::size_t m = std::min(kStreamChunk, targets.size() - i);
      std::size_t n = 0;
      for (std::size_t j = 0; j < m; ++j) {
        out[i + j] = 0;
        if (auto ray = occlusion_ray(from, targets[i + j])) {
          buf[n] = *ray;
          index[n++] = i + j;
        }
      }
      if (n == 0) continue;
      rtcOccluded1M(backend->scene(), &ctx, buf.data(), static_cast<unsigned>(n), sizeof(RTCRay));
      for (std::size_t j = 0; j < n; ++j)
        out[index[j]] = buf[j].tfar == -std::numeric_limits<float>::infinity() ? 1 : 0;
    }
  }
};

MapScene::MapScene(const MapSceneConfig& config) : MapScene(config, {}) {}
MapScene::MapScene(const MapSceneConfig& config, MapSceneBackendFactory backend) {
  impl_ = std::make_unique<Impl>(config, std::move(backend));
}
MapScene::~MapScene() = default;
MapScene::MapScene(MapScene&&) noexcept = default;
MapScene& MapScene::operator=(MapScene&&) noexcept = default;

const MapSceneConfig& MapScene::config() const {
  return impl_->config;
}
void MapScene::build(const VoxelGrid& grid) {
  impl_->build(grid);
}

void MapScene::update(const VoxelGrid& grid, std::span<const uint32_t> changed_blocks) {
  impl_->update(grid, changed_blocks);
}

std::optional<MapHit> MapScene::first_hit(const MapRay& ray) const {
  RTCIntersectContext ctx;
  rtcInitIntersectContext(&ctx);
  RTCRayHit rh = make_rayhit(ray);
  rtcIntersect1(impl_->backend->scene(), &ctx, &rh);
  return impl_->decode(rh);
}

std::optional<MapHit> MapScene::first_hit(const Vec3d& origin_W, const Vec3d& dir_W,
                                          double t_max_m) const {
  return first_hit(MapRay{origin_W.cast<float>(), dir_W.normalized().cast<float>(),
                          static_cast<float>(t_max_m)});
}

void MapScene::first_hits(std::span<const MapRay> rays,
                          std::span<std::optional<MapHit>> out) const {
  impl_->intersect_stream(rays, out);
}

void MapScene::first_hits_parallel(std::span<const MapRay> rays,
                                   std::span<std::optional<MapHit>> out) const {
  assert(rays.size() == out.size());
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, rays.size(), kParallelGrain),
                    [&](const tbb::blocked_range<std::size_t>& r) {
                      impl_->intersect_stream(rays.subspan(r.begin(), r.size()),
                                              out.subspan(r.begin(), r.size()));
                    });
}

bool MapScene::occluded(const Vec3d& from, const Vec3d& to) const {
  const auto ray = impl_->occlusion_ray(from, to);
  if (!ray) return false;
  RTCIntersectContext ctx;
  rtcInitIntersectContext(&ctx);
  RTCRay r = *ray;
  rtcOccluded1(impl_->backend->scene(), &ctx, &r);
  return r.tfar == -std::numeric_limits<float>::infinity();
}

void MapScene::occluded(const Vec3d& from, std::span<const Vec3d> targets,
                        std::span<uint8_t> out) const {
  impl_->occluded_stream(from, targets, out);
}

void MapScene::occluded_parallel(const Vec3d& from, std::span<const Vec3d> targets,
                                 std::span<uint8_t> out) const {
  assert(targets.size() == out.size());
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, targets.size(), kParallelGrain),
                    [&](const tbb::blocked_range<std::size_t>& r) {
                      impl_->occluded_stream(from, targets.subspan(r.begin(), r.size()),
                                             out.subspan(r.begin(), r.size()));
                    });
}

MapSceneStats MapScene::stats() const {
  MapSceneStats s;
  for (const OccMask& m : impl_->table.masks)
    s.blocks_with_geometry += detail::mask_empty(m) ? 0 : 1;
  s.primitives = impl_->backend->primitives();
  s.occupied_voxels = impl_->occupied_voxels;
  s.blocks_rebuilt_last_update = impl_->last_rebuilt;
  return s;
}

}  // namespace vsep
