// User-geometry backends of MapScene: kBlockMasks (one primitive per block, a DDA over
// its occupancy bit mask) and kVoxelBoxes (one box primitive per occupied voxel).
//
// Both intersect in double precision from Embree's single-precision ray, and break exact
// ties in distance towards the smaller voxel key, so the answer does not depend on the
// order in which Embree's BVH visits primitives.

#include <algorithm>
#include <cassert>
#include <cmath>
#include <limits>

#include "map_scene_backend.hpp"

namespace vsep::detail {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();
// User bounds are padded outward so that single-precision rounding never culls a ray the
// double-precision test would hit.
constexpr double kBoundsPadFraction = 1e-4;

struct RayD {
  double o[3];
  double d[3];
  double tnear;
  double tfar;
};

RayD load_ray(RTCRayN* ray, unsigned N, unsigned i) {
  return {{RTCRayN_org_x(ray, N, i), RTCRayN_org_y(ray, N, i), RTCRayN_org_z(ray, N, i)},
          {RTCRayN_dir_x(ray, N, i), RTCRayN_dir_y(ray, N, i), RTCRayN_dir_z(ray, N, i)},
          RTCRayN_tnear(ray, N, i),
          RTCRayN_tfar(ray, N, i)};
}

/// Entry distance of the ray into the box [lo, hi] (world, metres) clipped to [t0, t1],
/// or +inf when it misses. Rays starting inside report t0.
double box_entry(const RayD& r, const double lo[3], const double hi[3], double t0, double t1) {
  for (int a = 0; a < 3; ++a) {
    if (r.d[a] == 0.0) {
      if (r.o[a] < lo[a] || r.o[a] > hi[a]) return kInf;
      continue;
    }
    const double inv = 1.0 / r.d[a];
    double ta = (lo[a] - r.o[a]) * inv, tb = (hi[a] - r.o[a]) * inv;
    if (ta > tb) std::swap(ta, tb);
    t0 = std::max(t0, ta);
    t1 = std::min(t1, tb);
    if (t0 > t1) return kInf;
  }
  return t0;
}

/// Accepts a candidate hit at distance t on voxel `key` when it is nearer than the current
/// hit, or equally near with a smaller key. `current` decodes the current hit's key.
template <class Current>
bool better(float t, const VoxelKey& key, float tfar, unsigned current_geom, Current&& current) {
  if (t < tfar) return true;
  if (t > tfar) return false;
  if (current_geom == RTC_INVALID_GEOMETRY_ID) return true;  // t == t_max: inclusive
  return key < current();
}

void write_hit(RTCRayHitN* rh, unsigned N, unsigned i, float t, unsigned geomID, unsigned primID,
               float u, const RTCIntersectContext* ctx) {
  RTCRayN* ray = RTCRayHitN_RayN(rh, N);
  RTCHitN* hit = RTCRayHitN_HitN(rh, N);
  RTCRayN_tfar(ray, N, i) = t;
  RTCHitN_Ng_x(hit, N, i) = -RTCRayN_dir_x(ray, N, i);
  RTCHitN_Ng_y(hit, N, i) = -RTCRayN_dir_y(ray, N, i);
  RTCHitN_Ng_z(hit, N, i) = -RTCRayN_dir_z(ray, N, i);
  RTCHitN_u(hit, N, i) = u;
  RTCHitN_v(hit, N, i) = 0.0f;
  RTCHitN_primID(hit, N, i) = primID;
  RTCHitN_geomID(hit, N, i) = geomID;
  RTCHitN_instID(hit, N, i, 0) = ctx->instID[0];
}

// ---- kBlockMasks -------------------------------------------------------------------

struct MaskPrim {
  double origin[3] = {0, 0, 0};  // world corner of the block
  OccMask mask{};
  int lo[3] = {0, 0, 0};  // tight bounds of the occupied voxels, local, inclusive
  int hi[3] = {-1, -1, -1};
  [[nodiscard]] bool empty() const { return hi[0] < lo[0]; }
};

struct MaskGeometry {
  const MaskPrim* prims = nullptr;
  const BlockKey* keys = nullptr;
  double r = 0.0;
  double inv_r = 0.0;
};

struct MarchHit {
  double t = kInf;
  int local = -1;
};

/// DDA through the block's occupied bounds; the first occupied voxel within [tnear, tfar].
MarchHit march(const MaskGeometry& g, const MaskPrim& p, const RayD& r) {
  double s[3], dv[3];
  for (int a = 0; a < 3; ++a) {
    s[a] = (r.o[a] - p.origin[a]) * g.inv_r;  // voxel units, relative to the block corner
    dv[a] = r.d[a] * g.inv_r;                 // t stays in metres
  }
  double t0 = r.tnear, t1 = r.tfar;
  for (int a = 0; a < 3; ++a) {
    const double lo = p.lo[a], hi = p.hi[a] + 1.0;
    if (dv[a] == 0.0) {
      if (s[a] < lo || s[a] > hi) return {};
      continue;
    }
    const double inv = 1.0 / dv[a];
    double ta = (lo - s[a]) * inv, tb = (hi - s[a]) * inv;
    if (ta > tb) std::swap(ta, tb);
    t0 = std::max(t0, ta);
    t1 = std::min(t1, tb);
  }
  if (t0 > t1) return {};
  int v[3], step[3];
  for (int a = 0; a < 3; ++a) {
    const int k = static_cast<int>(std::floor(s[a] + t0 * dv[a]));
    v[a] = std::clamp(k, p.lo[a], p.hi[a]);
    step[a] = dv[a] > 0.0 ? 1 : (dv[a] < 0.0 ? -1 : 0);
  }
  double t = t0;
  for (;;) {
    if (mask_test(p.mask, v[0], v[1], v[2]))
      return {t, v[0] | (v[1] << kBlockShift) | (v[2] << (2 * kBlockShift))};
    int axis = -1;
    double t_next = kInf;
    for (int a = 0; a < 3; ++a) {  // strict <: ties step x before y before z, as the DDA
      if (step[a] == 0) continue;
      const double tc = (v[a] + (step[a] > 0 ? 1.0 : 0.0) - s[a]) / dv[a];
      if (tc < t_next) {
        t_next = tc;
        axis = a;
      }
    }
    if (axis < 0 || t_next > t1) return {};
    t = std::max(t, t_next);
    v[axis] += step[axis];
    if (v[axis] < p.lo[axis] || v[axis] > p.hi[axis]) return {};
  }
}

VoxelKey mask_key(const MaskGeometry& g, unsigned prim, float u) {
  return voxel_of(g.keys[prim], static_cast<int>(u));
}

void mask_bounds(const RTCBoundsFunctionArguments* args) {
  const auto& g = *static_cast<const MaskGeometry*>(args->geometryUserPtr);
  const MaskPrim& p = g.prims[args->primID];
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

void mask_intersect(const RTCIntersectFunctionNArguments* args) {
  const auto& g = *static_cast<const MaskGeometry*>(args->geometryUserPtr);
  const MaskPrim& p = g.prims[args->primID];
  RTCRayN* ray = RTCRayHitN_RayN(args->rayhit, args->N);
  RTCHitN* hit = RTCRayHitN_HitN(args->rayhit, args->N);
  for (unsigned i = 0; i < args->N; ++i) {
    if (args->valid[i] == 0) continue;
    const RayD r = load_ray(ray, args->N, i);
    const MarchHit h = march(g, p, r);
    if (h.local < 0) continue;
    const float t = static_cast<float>(h.t);
    const VoxelKey key = voxel_of(g.keys[args->primID], h.local);
    const unsigned cur_geom = RTCHitN_geomID(hit, args->N, i);
    if (!better(t, key, RTCRayN_tfar(ray, args->N, i), cur_geom, [&] {
          return cur_geom == args->geomID
                     ? mask_key(g, RTCHitN_primID(hit, args->N, i), RTCHitN_u(hit, args->N, i))
                     : VoxelKey{INT32_MIN, INT32_MIN, INT32_MIN};
        }))
      continue;
    write_hit(args->rayhit, args->N, i, t, args->geomID, args->primID, static_cast<float>(h.local),
              args->context);
  }
}

void mask_occluded(const RTCOccludedFunctionNArguments* args) {
  const auto& g = *static_cast<const MaskGeometry*>(args->geometryUserPtr);
  const MaskPrim& p = g.prims[args->primID];
  for (unsigned i = 0; i < args->N; ++i) {
    if (args->valid[i] == 0) continue;
    if (march(g, p, load_ray(args->ray, args->N, i)).local >= 0)
      RTCRayN_tfar(args->ray, args->N, i) = -std::numeric_limits<float>::infinity();
  }
}

class BlockMasks final : public SceneBackend {
 public:
  explicit BlockMasks(RTCDevice device)
      : scene_(rtcNewScene(device)), geom_(rtcNewGeometry(device, RTC_GEOMETRY_TYPE_USER)) {
    rtcSetGeometryBoundsFunction(geom_.get(), mask_bounds, nullptr);
    rtcSetGeometryIntersectFunction(geom_.get(), mask_intersect);
    rtcSetGeometryOccludedFunction(geom_.get(), mask_occluded);
    rtcSetGeometryUserPrimitiveCount(geom_.get(), 0);
    rtcSetGeometryUserData(geom_.get(), &data_);
    rtcCommitGeometry(geom_.get());
    rtcAttachGeometryByID(scene_.get(), geom_.get(), 0);
  }

  [[nodiscard]] RTCScene scene() const override { return scene_.get(); }

  void resize(std::size_t slots) override { prims_.resize(slots); }

  void rebuild(const VoxelGrid&, const SlotTable& table, std::span<const uint32_t> slots) override {
    keys_ = table.keys.data();
    r_ = table.resolution;
    for (const uint32_t s : slots) {
      MaskPrim& p = prims_[s];
      p = MaskPrim{};
      p.mask = table.masks[s];
      const BlockKey& k = table.keys[s];
      p.origin[0] = static_cast<double>(k.x) * kBlockSide * r_;
      p.origin[1] = static_cast<double>(k.y) * kBlockSide * r_;
      p.origin[2] = static_cast<double>(k.z) * kBlockSide * r_;
      int lo[3] = {kBlockSide, kBlockSide, kBlockSide}, hi[3] = {-1, -1, -1};
      for (int z = 0; z < kBlockSide; ++z) {
        uint64_t w = p.mask[static_cast<std::size_t>(z)];
        while (w != 0) {
          const int b = __builtin_ctzll(w);
          w &= w - 1;
          const int v[3] = {b & kBlockMask, b >> kBlockShift, z};
          for (int a = 0; a < 3; ++a) {
            lo[a] = std::min(lo[a], v[a]);
            hi[a] = std::max(hi[a], v[a]);
          }
        }
      }
      if (hi[0] < 0) continue;  // empty: stays out of the BVH
      for (int a = 0; a < 3; ++a) {
        p.lo[a] = lo[a];
        p.hi[a] = hi[a];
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

  [[nodiscard]] VoxelKey decode(const SlotTable& table, const RTCHit& hit) const override {
    return voxel_of(table.keys[hit.primID], static_cast<int>(hit.u));
  }

  [[nodiscard]] std::size_t primitives() const override {
    return static_cast<std::size_t>(
        std::count_if(prims_.begin(), prims_.end(), [](const MaskPrim& p) { return !p.empty(); }));
  }

 private:
  SceneHandle scene_;
  GeometryHandle geom_;
  std::vector<MaskPrim> prims_;
  const BlockKey* keys_ = nullptr;
  double r_ = 0.0;
  MaskGeometry data_;
};

// ---- kVoxelBoxes -------------------------------------------------------------------

class VoxelBoxes;

struct BoxSlot {
  const VoxelBoxes* owner = nullptr;
  BlockKey key;
  double origin[3] = {0, 0, 0};
  double r = 0.0;
  std::vector<uint16_t> locals;  // primitive -> local voxel index
  GeometryHandle geom;
  bool attached = false;

  void box(unsigned prim, double lo[3], double hi[3]) const {
    const int l = locals[prim];
    const int v[3] = {l & kBlockMask, (l >> kBlockShift) & kBlockMask, l >> (2 * kBlockShift)};
    for (int a = 0; a < 3; ++a) {
      lo[a] = origin[a] + v[a] * r;
      hi[a] = lo[a] + r;
    }
  }
};

class VoxelBoxes final : public SceneBackend {
 public:
  explicit VoxelBoxes(RTCDevice device) : device_(device), scene_(rtcNewScene(device)) {
    rtcSetSceneFlags(scene_.get(), RTC_SCENE_FLAG_DYNAMIC);
  }

  [[nodiscard]] RTCScene scene() const override { return scene_.get(); }

  void resize(std::size_t slots) override {
    while (slots_.size() < slots)
      slots_.push_back(std::make_unique<BoxSlot>());
  }

  void rebuild(const VoxelGrid&, const SlotTable& table, std::span<const uint32_t> slots) override {
    for (const uint32_t s : slots) {
      BoxSlot& b = *slots_[s];
      b.owner = this;
      b.key = table.keys[s];
      b.r = table.resolution;
      b.origin[0] = static_cast<double>(b.key.x) * kBlockSide * b.r;
      b.origin[1] = static_cast<double>(b.key.y) * kBlockSide * b.r;
      b.origin[2] = static_cast<double>(b.key.z) * kBlockSide * b.r;
      b.locals.clear();
      for (int l = 0; l < kBlockVoxels; ++l)
        if (mask_test(table.masks[s], l)) b.locals.push_back(static_cast<uint16_t>(l));
      if (b.locals.empty()) {
        if (b.attached) rtcDetachGeometry(scene_.get(), s);
        b.attached = false;
        b.geom.reset();
        continue;
      }
      if (!b.geom) {
        b.geom.reset(rtcNewGeometry(device_, RTC_GEOMETRY_TYPE_USER));
        rtcSetGeometryUserData(b.geom.get(), &b);
        rtcSetGeometryBoundsFunction(b.geom.get(), box_bounds, nullptr);
        rtcSetGeometryIntersectFunction(b.geom.get(), box_intersect);
        rtcSetGeometryOccludedFunction(b.geom.get(), box_occluded);
      }
      rtcSetGeometryUserPrimitiveCount(b.geom.get(), static_cast<unsigned>(b.locals.size()));
      rtcCommitGeometry(b.geom.get());
      if (!b.attached) rtcAttachGeometryByID(scene_.get(), b.geom.get(), s);
      b.attached = true;
    }
  }

  void commit() override { rtcCommitScene(scene_.get()); }

  [[nodiscard]] VoxelKey decode(const SlotTable&, const RTCHit& hit) const override {
    return key_of(hit.geomID, hit.primID);
  }

  [[nodiscard]] VoxelKey key_of(unsigned geom, unsigned prim) const {
    const BoxSlot& b = *slots_[geom];
    return voxel_of(b.key, b.locals[prim]);
  }

  [[nodiscard]] std::size_t primitives() const override {
    std::size_t n = 0;
    for (const auto& b : slots_)
      n += b->locals.size();
    return n;
  }

 private:
  static void box_bounds(const RTCBoundsFunctionArguments* args) {
    const auto& b = *static_cast<const BoxSlot*>(args->geometryUserPtr);
    double lo[3], hi[3];
    b.box(args->primID, lo, hi);
    const double pad = kBoundsPadFraction * b.r;
    RTCBounds* o = args->bounds_o;
    o->lower_x = static_cast<float>(lo[0] - pad);
    o->lower_y = static_cast<float>(lo[1] - pad);
    o->lower_z = static_cast<float>(lo[2] - pad);
    o->upper_x = static_cast<float>(hi[0] + pad);
    o->upper_y = static_cast<float>(hi[1] + pad);
    o->upper_z = static_cast<float>(hi[2] + pad);
  }

  static void box_intersect(const RTCIntersectFunctionNArguments* args) {
    const auto& b = *static_cast<const BoxSlot*>(args->geometryUserPtr);
    double lo[3], hi[3];
    b.box(args->primID, lo, hi);
    RTCRayN* ray = RTCRayHitN_RayN(args->rayhit, args->N);
    RTCHitN* hit = RTCRayHitN_HitN(args->rayhit, args->N);
    for (unsigned i = 0; i < args->N; ++i) {
      if (args->valid[i] == 0) continue;
      const RayD r = load_ray(ray, args->N, i);
      const double t = box_entry(r, lo, hi, r.tnear, r.tfar);
      if (t == kInf) continue;
      const float tf = static_cast<float>(t);
      const VoxelKey key = voxel_of(b.key, b.locals[args->primID]);
      const unsigned cur_geom = RTCHitN_geomID(hit, args->N, i);
      if (!better(tf, key, RTCRayN_tfar(ray, args->N, i), cur_geom,
                  [&] { return b.owner->key_of(cur_geom, RTCHitN_primID(hit, args->N, i)); }))
        continue;
      write_hit(args->rayhit, args->N, i, tf, args->geomID, args->primID, 0.0f, args->context);
    }
  }

  static void box_occluded(const RTCOccludedFunctionNArguments* args) {
    const auto& b = *static_cast<const BoxSlot*>(args->geometryUserPtr);
    double lo[3], hi[3];
    b.box(args->primID, lo, hi);
    for (unsigned i = 0; i < args->N; ++i) {
      if (args->valid[i] == 0) continue;
      const RayD r = load_ray(args->ray, args->N, i);
      if (box_entry(r, lo, hi, r.tnear, r.tfar) != kInf)
        RTCRayN_tfar(args->ray, args->N, i) = -std::numeric_limits<float>::infinity();
    }
  }

  RTCDevice device_;
  SceneHandle scene_;
  std::vector<std::unique_ptr<BoxSlot>> slots_;
};

}  // namespace

std::unique_ptr<SceneBackend> make_block_masks(RTCDevice device) {
  return std::make_unique<BlockMasks>(device);
}
std::unique_ptr<SceneBackend> make_voxel_boxes(RTCDevice device) {
  return std::make_unique<VoxelBoxes>(device);
}

}  // namespace vsep::detail
