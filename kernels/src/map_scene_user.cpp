// The production backend of MapScene: one Embree user box primitive per occupied voxel.
// (The alternatives the benchmarks compare it with are in tests/support/map_scene_*.cpp.)
//
// It intersects in double precision from Embree's single-precision ray, and break exact
// ties in distance towards the smaller voxel key, so the answer does not depend on the
// order in which Embree's BVH visits primitives.

#include <algorithm>
#include <cassert>
#include <cmath>
#include <limits>

#include "vsep/kernels/detail/map_scene_backend.hpp"
#include "vsep/kernels/detail/map_scene_user_geometry.hpp"

namespace vsep::detail {
namespace {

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
  VoxelBoxes(RTCDevice device, bool fast_build)
      : device_(device), fast_build_(fast_build), scene_(rtcNewScene(device)) {
    rtcSetSceneFlags(scene_.get(), RTC_SCENE_FLAG_DYNAMIC);
    if (fast_build_) rtcSetSceneBuildQuality(scene_.get(), RTC_BUILD_QUALITY_LOW);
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
        if (fast_build_) rtcSetGeometryBuildQuality(b.geom.get(), RTC_BUILD_QUALITY_LOW);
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
  bool fast_build_;
  SceneHandle scene_;
  std::vector<std::unique_ptr<BoxSlot>> slots_;
};

}  // namespace

std::unique_ptr<SceneBackend> make_voxel_boxes(RTCDevice device, bool fast_build) {
  return std::make_unique<VoxelBoxes>(device, fast_build);
}

}  // namespace vsep::detail
