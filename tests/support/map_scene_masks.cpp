// Alternative MapScene backends kept for the tests and benchmarks that compare
// representations (bench/README.md, "Map scene"): kBlockMasks / kBrickMasks, one Embree user
// primitive per block or 4^3 brick, a DDA over its occupancy bit mask. Intersection in double
// precision from Embree's single-precision ray, exact ties broken towards the smaller voxel
// key, as the production voxel boxes do (vsep/kernels/detail/map_scene_user_geometry.hpp).

#include <algorithm>
#include <array>
#include <cassert>
#include <cmath>
#include <limits>

#include "support/map_scene_backends.hpp"
#include "vsep/kernels/detail/map_scene_backend.hpp"
#include "vsep/kernels/detail/map_scene_user_geometry.hpp"

namespace vsep::detail {
namespace {

// ---- kBlockMasks / kBrickMasks ------------------------------------------------------
//
// A primitive is a brick of S^3 voxels (S = 8: the whole block; S = 4: one eighth of it,
// whose occupancy fits one 64-bit word), bounded by the box of its occupied voxels.

template <int S>
struct MaskPrim {
  static constexpr int kWords = (S * S * S + 63) / 64;
  double origin[3] = {0, 0, 0};         // world corner of the brick
  std::array<uint64_t, kWords> mask{};  // bit x + S y + S^2 z
  int lo[3] = {0, 0, 0};                // tight bounds of the occupied voxels, inclusive
  int hi[3] = {-1, -1, -1};
  [[nodiscard]] bool empty() const { return hi[0] < lo[0]; }
  [[nodiscard]] bool test(int x, int y, int z) const {
    const int i = x + S * (y + S * z);
    return (mask[static_cast<std::size_t>(i >> 6)] >> (i & 63)) & 1u;
  }
};

template <int S>
struct MaskGeometry {
  static constexpr int kBricksPerBlock = (kBlockSide / S) * (kBlockSide / S) * (kBlockSide / S);
  const MaskPrim<S>* prims = nullptr;
  const BlockKey* keys =
      nullptr;  // per slot; primitive p is brick p % kBricksPerBlock of slot p / kBricksPerBlock
  double r = 0.0;
  double inv_r = 0.0;

  /// Block-local voxel index of voxel (x, y, z) of brick `prim`.
  [[nodiscard]] static int block_local(unsigned prim, int x, int y, int z) {
    constexpr int kPerAxis = kBlockSide / S;
    const int b = static_cast<int>(prim % kBricksPerBlock);
    const int bx = b % kPerAxis, by = (b / kPerAxis) % kPerAxis, bz = b / (kPerAxis * kPerAxis);
    return (bx * S + x) | ((by * S + y) << kBlockShift) | ((bz * S + z) << (2 * kBlockShift));
  }
  [[nodiscard]] VoxelKey key(unsigned prim, float u) const {
    return voxel_of(keys[prim / kBricksPerBlock], static_cast<int>(u));
  }
};

struct MarchHit {
  double t = kInf;
  int x = -1, y = -1, z = -1;
};

/// DDA through the brick's occupied bounds; the first occupied voxel within [tnear, tfar].
template <int S>
MarchHit march(const MaskGeometry<S>& g, const MaskPrim<S>& p, const RayD& r) {
  double s[3], inv[3];
  int step[3];
  double t0 = r.tnear, t1 = r.tfar;
  for (int a = 0; a < 3; ++a) {
    s[a] = (r.o[a] - p.origin[a]) * g.inv_r;  // voxel units, relative to the brick corner
    const double dv = r.d[a] * g.inv_r;       // t stays in metres
    const double lo = p.lo[a], hi = p.hi[a] + 1.0;
    if (dv == 0.0) {
      if (s[a] < lo || s[a] > hi) return {};
      step[a] = 0;
      inv[a] = kInf;
      continue;
    }
    step[a] = dv > 0.0 ? 1 : -1;
    inv[a] = 1.0 / dv;
    double ta = (lo - s[a]) * inv[a], tb = (hi - s[a]) * inv[a];
    if (ta > tb) std::swap(ta, tb);
    t0 = std::max(t0, ta);
    t1 = std::min(t1, tb);
  }
  if (t0 > t1) return {};
  int v[3];
  double t_next[3];
  for (int a = 0; a < 3; ++a) {
    const double q = s[a] + t0 * r.d[a] * g.inv_r;
    v[a] = std::clamp(static_cast<int>(std::floor(q)), p.lo[a], p.hi[a]);
    t_next[a] = step[a] == 0 ? kInf : (v[a] + (step[a] > 0 ? 1.0 : 0.0) - s[a]) * inv[a];
  }
  double t = t0;
  for (;;) {
    if (p.test(v[0], v[1], v[2])) return {t, v[0], v[1], v[2]};
    // Strict <: ties step x before y before z, as vsep::traverse does.
    int axis = t_next[0] < t_next[1] ? 0 : 1;
    if (t_next[2] < t_next[axis]) axis = 2;
    if (t_next[axis] > t1) return {};
    t = std::max(t, t_next[axis]);
    v[axis] += step[axis];
    if (v[axis] < p.lo[axis] || v[axis] > p.hi[axis]) return {};
    t_next[axis] = (v[axis] + (step[axis] > 0 ? 1.0 : 0.0) - s[axis]) * inv[axis];
  }
}

template <int S>
void mask_bounds(const RTCBoundsFunctionArguments* args) {
  const auto& g = *static_cast<const MaskGeometry<S>*>(args->geometryUserPtr);
  const MaskPrim<S>& p = g.prims[args->primID];
  RTCBounds* b = args->bounds_o;
  if (p.empty()) {  // invalid bounds: Embree leaves the primitive out of the BVH
    b->lower_x = b->lower_y = b->lower_z = std::numeric_limits<float>::infinity();
    b->upper_x = b->upper_y = b->upper_z = -std::numeric_limits<float>::infinity();
    return;
  }
  const double pad = kBoundsPadFraction * g.r;
  b->lower_x = static_cast<float>(p.origin[0] + p.lo[0] * g.r - pad);
  b->lower_y = static_cast<float>(p.origin[1] + p.lo[1] * g.r - pad);
  b->lower_z = static_cast<float>(p.origin[2] + p.lo[2] * g.r - pad);
  b->upper_x = static_cast<float>(p.origin[0] + (p.hi[0] + 1) * g.r + pad);
  b->upper_y = static_cast<float>(p.origin[1] + (p.hi[1] + 1) * g.r + pad);
  b->upper_z = static_cast<float>(p.origin[2] + (p.hi[2] + 1) * g.r + pad);
}

template <int S>
void mask_intersect(const RTCIntersectFunctionNArguments* args) {
  const auto& g = *static_cast<const MaskGeometry<S>*>(args->geometryUserPtr);
  const MaskPrim<S>& p = g.prims[args->primID];
  RTCRayN* ray = RTCRayHitN_RayN(args->rayhit, args->N);
  RTCHitN* hit = RTCRayHitN_HitN(args->rayhit, args->N);
  for (unsigned i = 0; i < args->N; ++i) {
    if (args->valid[i] == 0) continue;
    const RayD r = load_ray(ray, args->N, i);
    const MarchHit h = march(g, p, r);
    if (h.x < 0) continue;
    const float t = static_cast<float>(h.t);
    const int local = MaskGeometry<S>::block_local(args->primID, h.x, h.y, h.z);
    const VoxelKey key = g.key(args->primID, static_cast<float>(local));
    const unsigned cur_geom = RTCHitN_geomID(hit, args->N, i);
    if (!better(t, key, RTCRayN_tfar(ray, args->N, i), cur_geom, [&] {
          return cur_geom == args->geomID
                     ? g.key(RTCHitN_primID(hit, args->N, i), RTCHitN_u(hit, args->N, i))
                     : VoxelKey{INT32_MIN, INT32_MIN, INT32_MIN};
        }))
      continue;
    write_hit(args->rayhit, args->N, i, t, args->geomID, args->primID, static_cast<float>(local),
              args->context);
  }
}

template <int S>
void mask_occluded(const RTCOccludedFunctionNArguments* args) {
  const auto& g = *static_cast<const MaskGeometry<S>*>(args->geometryUserPtr);
  const MaskPrim<S>& p = g.prims[args->primID];
  for (unsigned i = 0; i < args->N; ++i) {
    if (args->valid[i] == 0) continue;
    if (march(g, p, load_ray(args->ray, args->N, i)).x >= 0)
      RTCRayN_tfar(args->ray, args->N, i) = -std::numeric_limits<float>::infinity();
  }
}

template <int S>
class BrickMasks final : public SceneBackend {
  static constexpr int kPerBlock = MaskGeometry<S>::kBricksPerBlock;
  static constexpr int kPerAxis = kBlockSide / S;

 public:
  BrickMasks(RTCDevice device, bool fast_build)
      : scene_(rtcNewScene(device)), geom_(rtcNewGeometry(device, RTC_GEOMETRY_TYPE_USER)) {
    if (fast_build) {
      rtcSetSceneBuildQuality(scene_.get(), RTC_BUILD_QUALITY_LOW);
      rtcSetGeometryBuildQuality(geom_.get(), RTC_BUILD_QUALITY_LOW);
    }
    rtcSetGeometryBoundsFunction(geom_.get(), mask_bounds<S>, nullptr);
    rtcSetGeometryIntersectFunction(geom_.get(), mask_intersect<S>);
    rtcSetGeometryOccludedFunction(geom_.get(), mask_occluded<S>);
    rtcSetGeometryUserPrimitiveCount(geom_.get(), 0);
    rtcSetGeometryUserData(geom_.get(), &data_);
    rtcCommitGeometry(geom_.get());
    rtcAttachGeometryByID(scene_.get(), geom_.get(), 0);
  }

  [[nodiscard]] RTCScene scene() const override { return scene_.get(); }

  void resize(std::size_t slots) override { prims_.resize(slots * kPerBlock); }

  void rebuild(const VoxelGrid&, const SlotTable& table, std::span<const uint32_t> slots) override {
    keys_ = table.keys.data();
    r_ = table.resolution;
    for (const uint32_t s : slots) {
      const BlockKey& k = table.keys[s];
      for (int b = 0; b < kPerBlock; ++b) {
        MaskPrim<S>& p =
            prims_[static_cast<std::size_t>(s) * kPerBlock + static_cast<std::size_t>(b)];
        p = MaskPrim<S>{};
        const int off[3] = {(b % kPerAxis) * S, ((b / kPerAxis) % kPerAxis) * S,
                            (b / (kPerAxis * kPerAxis)) * S};
        p.origin[0] = (static_cast<double>(k.x) * kBlockSide + off[0]) * r_;
        p.origin[1] = (static_cast<double>(k.y) * kBlockSide + off[1]) * r_;
        p.origin[2] = (static_cast<double>(k.z) * kBlockSide + off[2]) * r_;
        int lo[3] = {S, S, S}, hi[3] = {-1, -1, -1};
        for (int z = 0; z < S; ++z)
          for (int y = 0; y < S; ++y)
            for (int x = 0; x < S; ++x) {
              if (!mask_test(table.masks[s], off[0] + x, off[1] + y, off[2] + z)) continue;
              const int i = x + S * (y + S * z);
              p.mask[static_cast<std::size_t>(i >> 6)] |= uint64_t{1} << (i & 63);
              const int v[3] = {x, y, z};
              for (int a = 0; a < 3; ++a) {
                lo[a] = std::min(lo[a], v[a]);
                hi[a] = std::max(hi[a], v[a]);
              }
            }
        if (hi[0] < 0) continue;  // empty: stays out of the BVH
        for (int a = 0; a < 3; ++a) {
          p.lo[a] = lo[a];
          p.hi[a] = hi[a];
        }
      }
    }
  }

  void commit() override {
    data_ = {prims_.data(), keys_, r_, r_ > 0.0 ? 1.0 / r_ : 0.0};
    rtcSetGeometryUserPrimitiveCount(geom_.get(), static_cast<unsigned>(prims_.size()));
    rtcSetGeometryUserData(geom_.get(), &data_);
    rtcCommitGeometry(geom_.get());
    rtcCommitScene(scene_.get());
  }

  [[nodiscard]] VoxelKey decode(const SlotTable&, const RTCHit& hit) const override {
    return data_.key(hit.primID, hit.u);
  }

  [[nodiscard]] std::size_t primitives() const override {
    return static_cast<std::size_t>(std::count_if(prims_.begin(), prims_.end(),
                                                  [](const MaskPrim<S>& p) { return !p.empty(); }));
  }

 private:
  SceneHandle scene_;
  GeometryHandle geom_;
  std::vector<MaskPrim<S>> prims_;
  const BlockKey* keys_ = nullptr;
  double r_ = 0.0;
  MaskGeometry<S> data_;
};

}  // namespace

std::unique_ptr<SceneBackend> make_block_masks(RTCDevice device, bool fast_build) {
  return std::make_unique<BrickMasks<kBlockSide>>(device, fast_build);
}
std::unique_ptr<SceneBackend> make_brick_masks(RTCDevice device, bool fast_build) {
  return std::make_unique<BrickMasks<4>>(device, fast_build);
}

}  // namespace vsep::detail
