#pragma once
// Internal to the gain kernels (kernels/src/gains/): the per-grid indices the kernels read
// (salient points, occluders, both grouped with bounding balls) and the per-thread scratch.

#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <limits>
#include <vector>

#include "vsep/kernels/frustum.hpp"
#include "vsep/kernels/voxel_grid.hpp"

namespace vsep {

/// A salient voxel that can contribute to eq. (11): occupied, labelled salient (not
/// inhibited), with its centre and S_m. Collected once per call (per batch for batches).
struct SalientPoint {
  Vec3d centre;
  double saliency;
  VoxelKey key;
};

/// The bounding balls of an index's buckets, as the arrays Frustum::may_intersect_balls takes:
/// ball i encloses bucket i's box.
struct BucketBalls {
  std::vector<double> x, y, z, radius;
  void clear() { x.clear(), y.clear(), z.clear(), radius.clear(); }
  /// The ball around `box`, with room for rounding (the box's corners would lie on it).
  void push_back(const Aabb& box) {
    const Vec3d centre = box.center();
    x.push_back(centre.x()), y.push_back(centre.y()), z.push_back(centre.z());
    radius.push_back(0.5 * box.size().norm() * (1.0 + 1e-6));
  }
  /// The indices of the balls that may meet the frustum, into kept (resized to fit).
  /// Out of line as in gains.cpp (evaluator_impl.hpp, "Inlining").
  [[gnu::noinline]] std::size_t cull(const Frustum& frustum, std::vector<uint32_t>& kept) const {
    if (kept.size() < radius.size()) kept.resize(radius.size());
    return frustum.may_intersect_balls(x.data(), y.data(), z.data(), radius.data(), radius.size(),
                                       kept.data());
  }
};

/// The salient points grouped by 8^3 block, each group with a bounding ball, so that a
/// viewpoint skips groups out of range or frustum with one test.
struct SalientIndex {
  struct Bucket {
    uint32_t begin, end;  // its points
  };
  std::vector<SalientPoint> points;  // sorted by block, then by key
  std::vector<Bucket> buckets;
  BucketBalls balls;  // buckets[i]'s ball, around its points' centres
};

/// The occupied voxels of a grid, grouped by 4^3 brick, each group with a bounding ball and
/// box: the occluders of the shadow scan (exploration_scan). The order is the grid's block
/// order; the scan only takes minima over it, so its results do not depend on the order.
struct OccupiedIndex {
  struct Bucket {
    uint32_t begin, end;  // its voxels' centres
    Aabb box;             // of the group's voxels (their boxes, not their centres)
  };
  std::vector<Vec3d> centres;
  std::vector<Bucket> buckets;
  BucketBalls balls;  // buckets[i]'s ball, around its box

  void build(const VoxelGrid& grid) {
    centres.clear();
    buckets.clear();
    balls.clear();
    const float lo_occ = grid.log_odds_occupied();
    // One group per 4^3 brick of a block: tighter balls than whole blocks cull more voxels.
    constexpr int kBrick = kBlockSide / 2;
    const Vec3d half = Vec3d::Constant(0.5 * grid.resolution());
    grid.for_each_block([&](const BlockKey& b, const VoxelBlock& block) {
      if (block.occupied_count == 0) return;  // (VoxelGrid keeps the count)
      for (int brick = 0; brick < 8; ++brick) {
        const int bx = (brick & 1) * kBrick, by = (brick >> 1 & 1) * kBrick,
                  bz = (brick >> 2) * kBrick;
        const auto begin = static_cast<uint32_t>(centres.size());
        Aabb box{Vec3d::Constant(std::numeric_limits<double>::infinity()),
                 Vec3d::Constant(-std::numeric_limits<double>::infinity())};
        for (int z = bz; z < bz + kBrick; ++z)
          for (int y = by; y < by + kBrick; ++y)
            for (int x = bx; x < bx + kBrick; ++x) {
              const int v = x + kBlockSide * (y + kBlockSide * z);  // local_index order
              if (!block.is_known(v) || block.log_odds[static_cast<std::size_t>(v)] < lo_occ)
                continue;
              const Vec3d c = grid.center_of(voxel_of(b, v));
              centres.push_back(c);
              box.min = box.min.cwiseMin(c);
              box.max = box.max.cwiseMax(c);
            }
        const auto end = static_cast<uint32_t>(centres.size());
        if (end > begin) {
          const Aabb voxels{box.min - half, box.max + half};
          buckets.push_back({begin, end, voxels});
          balls.push_back(voxels);
        }
      }
    });
  }
};

// Per-thread scratch. The visited set is a dense cube of 32-bit stamps centred on the
// viewpoint's voxel, large enough for every voxel a ray of length d_max can reach:
//   bits 31..24 epoch (1..255): the voxel was visited in this call when it matches;
//   bit 23      done: decided already, or can never count (outside V^E or the frustum);
//   bits 22..21 class: unknown 0, free 1, occupied 2;
//   bit 20      near: an occupied voxel lies in its 3x3x3 neighbourhood (itself included).
// The first visit reads the grid and fills the stamp; later rays read only the stamp. On
// epoch wrap-around the cube is cleared, once every 255 calls.
struct GainScratch {
  std::vector<uint32_t> stamps;
  uint32_t epoch = 0;
  std::vector<Vec3d> dir_W;     // per ray: world direction
  std::vector<Vec3d> inv_dir;   // per ray: 1 / direction, per axis
  std::vector<double> t_end_m;  // per ray: march length (0: ray skipped)
  SalientIndex salient;         // single saliency calls: the candidates
  struct NearVoxel {
    int64_t idx;  // in the visited cube
    double dist_sq_m2;
    uint32_t flags;  // class | kNearOccupied
  };
  std::vector<NearVoxel> near;  // exploration: eligible, non-occupied voxels of the near field
  struct Visited {
    int64_t idx;  // in the visited cube
    VoxelKey key;
  };
  std::vector<Visited> visited;   // exploration: eligible voxels first reached by a ray
  std::vector<float> min_depth;   // shadow scan: per pixel, a lower bound of occluder distance
  std::vector<uint32_t> kept;     // the buckets a frustum may meet (BucketBalls::cull)
  std::vector<VoxelKey> blocker;  // shadow scan: per pixel, the last walk's blocking voxel
  OccupiedIndex occupied;         // single shadow-scan calls: the occluders

  static constexpr uint32_t kMaxEpoch = 255;
  void next_epoch() { advance(stamps, epoch, kMaxEpoch); }
  /// The next epoch of a stamp cube (1..max_epoch): on wrap-around the cube is cleared, so
  /// that no stamp of an earlier call matches.
  static void advance(std::vector<uint32_t>& cube, uint32_t& current, uint32_t max_epoch) {
    if (++current > max_epoch) {
      std::fill(cube.begin(), cube.end(), 0u);
      current = 1;
    }
  }

  // The saliency kernel's own cube of the same size, for walks on the hash map (single calls,
  // and grids too large for the dense copy; allocated on the first such call; walks on the
  // dense copy read its bytes instead): it keeps only a class per voxel, so its epoch has 30
  // bits and the cube is cleared once every 2^30 calls instead of every 255 (the clears were
  // 9 % of the saliency gains' instructions in BM_PlanIteration/vsep).
  std::vector<uint32_t> saliency_stamps;  // epoch << 2 | class
  uint32_t saliency_epoch = 0;
  static constexpr uint32_t kMaxSaliencyEpoch = (1u << 30) - 1;
  void next_saliency_epoch(std::size_t cube_voxels) {
    if (saliency_stamps.size() != cube_voxels) {
      saliency_stamps.assign(cube_voxels, 0u);
      saliency_epoch = 0;
    }
    advance(saliency_stamps, saliency_epoch, kMaxSaliencyEpoch);
  }
};

/// The salient points of the grid (occupied, labelled salient), grouped by block
/// (prepared_grid.cpp).
void collect_salient(const VoxelGrid& grid, SalientIndex& out);

}  // namespace vsep
