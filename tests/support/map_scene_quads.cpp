// Alternative MapScene backend kept for the tests and benchmarks (kBlockQuads): one Embree quad
// geometry per block holding the exposed faces of its occupied voxels, all in one dynamic scene.
//
// A face is exposed when the voxel across it is not occupied. With culling across blocks,
// the voxel across a block boundary is looked up in the neighbour's mask, so MapScene
// rebuilds a neighbour whenever the layer facing it changed; without, boundary faces are
// always emitted (faces between two occupied voxels can only be hit from inside one).

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <cstring>

#include "support/map_scene_backends.hpp"
#include "vsep/kernels/detail/map_scene_backend.hpp"

namespace vsep::detail {
namespace {

constexpr int kLattice = kBlockSide + 1;  // voxel corners per axis in a block

struct QuadMesh {
  std::vector<float> vertices;       // x, y, z per vertex
  std::vector<uint32_t> indices;     // 4 per quad
  std::vector<uint16_t> prim_local;  // quad -> local voxel index
};

void make_mesh(const VoxelGrid& grid, const SlotTable& table, uint32_t slot, bool cull_across,
               QuadMesh& out) {
  out.vertices.clear();
  out.indices.clear();
  out.prim_local.clear();
  const OccMask& m = table.masks[slot];
  const BlockKey bk = table.keys[slot];
  std::array<const OccMask*, 6> nb{};
  if (cull_across) {
    for (int d = 0; d < 6; ++d) {
      const auto& dir = kFaceDirs[static_cast<std::size_t>(d)];
      const auto j = grid.block_index(BlockKey{bk.x + dir[0], bk.y + dir[1], bk.z + dir[2]});
      if (j && *j < table.masks.size()) nb[static_cast<std::size_t>(d)] = &table.masks[*j];
    }
  }
  std::array<uint32_t, kLattice * kLattice * kLattice> vid;
  vid.fill(~0u);
  const double r = table.resolution;
  const double base[3] = {static_cast<double>(bk.x) * kBlockSide,
                          static_cast<double>(bk.y) * kBlockSide,
                          static_cast<double>(bk.z) * kBlockSide};
  auto vertex = [&](const int c[3]) {
    uint32_t& id = vid[static_cast<std::size_t>(c[0] + kLattice * (c[1] + kLattice * c[2]))];
    if (id == ~0u) {
      id = static_cast<uint32_t>(out.vertices.size() / 3);
      for (int a = 0; a < 3; ++a)
        out.vertices.push_back(static_cast<float>((base[a] + c[a]) * r));
    }
    return id;
  };
  for (int z = 0; z < kBlockSide; ++z) {
    uint64_t w = m[static_cast<std::size_t>(z)];
    while (w != 0) {
      const int b = __builtin_ctzll(w);
      w &= w - 1;
      const int v[3] = {b & kBlockMask, b >> kBlockShift, z};
      for (int d = 0; d < 6; ++d) {
        const auto& dir = kFaceDirs[static_cast<std::size_t>(d)];
        int n[3] = {v[0] + dir[0], v[1] + dir[1], v[2] + dir[2]};
        const bool inside = n[0] >= 0 && n[0] < kBlockSide && n[1] >= 0 && n[1] < kBlockSide &&
                            n[2] >= 0 && n[2] < kBlockSide;
        bool covered = false;
        if (inside) {
          covered = mask_test(m, n[0], n[1], n[2]);
        } else if (const OccMask* o = nb[static_cast<std::size_t>(d)]) {
          covered = mask_test(*o, n[0] & kBlockMask, n[1] & kBlockMask, n[2] & kBlockMask);
        }
        if (covered) continue;
        const int a = d / 2, ba = (a + 1) % 3, ea = (a + 2) % 3;
        int c[4][3];
        for (auto& q : c) {
          q[0] = v[0];
          q[1] = v[1];
          q[2] = v[2];
          q[a] += d % 2;  // the face plane
        }
        c[1][ba] += 1;
        c[2][ba] += 1;
        c[2][ea] += 1;
        c[3][ea] += 1;
        for (auto& q : c)
          out.indices.push_back(vertex(q));
        out.prim_local.push_back(static_cast<uint16_t>(b + 64 * z));
      }
    }
  }
}

class BlockQuads final : public SceneBackend {
 public:
  BlockQuads(RTCDevice device, bool cull_across, bool fast_build)
      : device_(device),
        cull_across_(cull_across),
        fast_build_(fast_build),
        scene_(rtcNewScene(device)) {
    // ROBUST: rays through shared edges and vertices of neighbouring quads must not slip
    // through (watertight traversal).
    rtcSetSceneFlags(scene_.get(), RTC_SCENE_FLAG_DYNAMIC | RTC_SCENE_FLAG_ROBUST);
    if (fast_build_) rtcSetSceneBuildQuality(scene_.get(), RTC_BUILD_QUALITY_LOW);
  }

  [[nodiscard]] RTCScene scene() const override { return scene_.get(); }

  void resize(std::size_t slots) override {
    meshes_.resize(slots);
    geoms_.resize(slots);
  }

  void rebuild(const VoxelGrid& grid, const SlotTable& table,
               std::span<const uint32_t> slots) override {
    tbb::parallel_for(tbb::blocked_range<std::size_t>(0, slots.size(), 4), [&](const auto& range) {
      for (std::size_t j = range.begin(); j < range.end(); ++j)
        make_mesh(grid, table, slots[j], cull_across_, meshes_[slots[j]]);
    });
    for (const uint32_t s : slots) {
      const QuadMesh& q = meshes_[s];
      GeometryHandle& g = geoms_[s];
      if (q.prim_local.empty()) {
        if (g) rtcDetachGeometry(scene_.get(), s);
        g.reset();
        continue;
      }
      const bool fresh = !g;
      if (fresh) {
        g.reset(rtcNewGeometry(device_, RTC_GEOMETRY_TYPE_QUAD));
        if (fast_build_) rtcSetGeometryBuildQuality(g.get(), RTC_BUILD_QUALITY_LOW);
      }
      const std::size_t nv = q.vertices.size() / 3;
      auto* vb = static_cast<float*>(rtcSetNewGeometryBuffer(
          g.get(), RTC_BUFFER_TYPE_VERTEX, 0, RTC_FORMAT_FLOAT3, 3 * sizeof(float), nv));
      std::memcpy(vb, q.vertices.data(), q.vertices.size() * sizeof(float));
      auto* ib = static_cast<uint32_t*>(
          rtcSetNewGeometryBuffer(g.get(), RTC_BUFFER_TYPE_INDEX, 0, RTC_FORMAT_UINT4,
                                  4 * sizeof(uint32_t), q.prim_local.size()));
      std::memcpy(ib, q.indices.data(), q.indices.size() * sizeof(uint32_t));
      rtcCommitGeometry(g.get());
      if (fresh) rtcAttachGeometryByID(scene_.get(), g.get(), s);
    }
  }

  void commit() override { rtcCommitScene(scene_.get()); }

  [[nodiscard]] VoxelKey decode(const SlotTable& table, const RTCHit& hit) const override {
    return voxel_of(table.keys[hit.geomID], meshes_[hit.geomID].prim_local[hit.primID]);
  }

  [[nodiscard]] std::size_t primitives() const override {
    std::size_t n = 0;
    for (const auto& m : meshes_)
      n += m.prim_local.size();
    return n;
  }

  [[nodiscard]] bool rebuilds_neighbours() const override { return cull_across_; }

 private:
  RTCDevice device_;
  bool cull_across_;
  bool fast_build_;
  SceneHandle scene_;
  std::vector<QuadMesh> meshes_;
  std::vector<GeometryHandle> geoms_;
};

}  // namespace

std::unique_ptr<SceneBackend> make_block_quads(RTCDevice device, bool cull_across_blocks,
                                               bool fast_build) {
  return std::make_unique<BlockQuads>(device, cull_across_blocks, fast_build);
}

}  // namespace vsep::detail
