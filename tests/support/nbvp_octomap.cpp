#include "support/nbvp_octomap.hpp"

#include <algorithm>
#include <cassert>
#include <cmath>
#include <optional>
#include <stdexcept>

#include "vsep/kernels/grid_accessor.hpp"

namespace vsep::test {
namespace {

constexpr int32_t kOctomapKeyOffset = 32768;  // tree_max_val of a depth-16 OcTree

octomap::point3d to_point(const Vec3d& p) {
  return {static_cast<float>(p.x()), static_cast<float>(p.y()), static_cast<float>(p.z())};
}

octomap::OcTreeKey to_key(const VoxelKey& k) {
  assert(std::abs(k.x) < kOctomapKeyOffset && std::abs(k.y) < kOctomapKeyOffset &&
         std::abs(k.z) < kOctomapKeyOffset);
  return {static_cast<uint16_t>(k.x + kOctomapKeyOffset),
          static_cast<uint16_t>(k.y + kOctomapKeyOffset),
          static_cast<uint16_t>(k.z + kOctomapKeyOffset)};
}

/// The line of sight origin -> target (whose key is target_key) on the tree: computeRayKeys,
/// every key but the target's searched; occupied cells block, and unknown ones too when
/// `unknown_blocks`. A ray computeRayKeys cannot trace counts as clear (as NBVP's
/// getVisibility).
bool octree_line_clear(const octomap::OcTree& tree, const octomap::point3d& origin,
                       const octomap::point3d& target, const octomap::OcTreeKey& target_key,
                       octomap::KeyRay& keys, bool unknown_blocks) {
  if (!tree.computeRayKeys(origin, target, keys)) return true;
  for (const octomap::OcTreeKey& key : keys) {
    if (key == target_key) continue;
    const octomap::OcTreeNode* on_ray = tree.search(key);
    if (on_ray == nullptr ? unknown_blocks : tree.isNodeOccupied(on_ray)) return false;
  }
  return true;
}

}  // namespace

std::unique_ptr<octomap::OcTree> to_octree(const VoxelGrid& grid) {
  auto tree = std::make_unique<octomap::OcTree>(grid.resolution());
  const OccupancyParams& o = grid.config().occupancy;
  tree->setProbHit(o.prob_hit);
  tree->setProbMiss(o.prob_miss);
  tree->setClampingThresMin(o.clamp_min);
  tree->setClampingThresMax(o.clamp_max);
  tree->setOccupancyThres(o.occupied_threshold);
  grid.for_each_block([&](const BlockKey& b, const VoxelBlock& block) {
    for (int i = 0; i < kBlockVoxels; ++i) {
      if (!block.is_known(i)) continue;
      tree->setNodeValue(to_key(voxel_of(b, i)), block.log_odds[static_cast<std::size_t>(i)],
                         /*lazy_eval=*/true);
    }
  });
  tree->updateInnerOccupancy();
  tree->prune();
  return tree;
}

NbvpOctomapGain::NbvpOctomapGain(const octomap::OcTree& tree, const VoxelGrid& grid,
                                 const GainConfig& config, NbvpCosts costs)
    : tree_(&tree),
      config_(config),
      bounds_min_(grid.bounds_min_key()),
      bounds_max_(grid.bounds_max_key()),
      extent_min_(grid.extent_min_key()),
      extent_max_(grid.extent_max_key()),
      costs_(costs) {
  validate(config_);
  if (std::abs(tree.getResolution() - grid.resolution()) > 1e-9)
    throw std::invalid_argument("NbvpOctomapGain: tree and grid resolutions differ");
  const double th = std::tan(0.5 * config_.camera.fov_horizontal_rad);
  const double tv = std::tan(0.5 * config_.camera.fov_vertical_rad);
  normals_C_[0] = Vec3d(-1.0, 0.0, th).normalized();  // right plane: x <= th z
  normals_C_[1] = Vec3d(1.0, 0.0, th).normalized();   // left plane
  normals_C_[2] = Vec3d(0.0, -1.0, tv).normalized();  // lower plane (y down)
  normals_C_[3] = Vec3d(0.0, 1.0, tv).normalized();   // upper plane
  const Eigen::Matrix3d R_B_C = camera_mount(config_.camera.pitch_down_rad).linear();
  for (int k = 0; k < 4; ++k)
    normals_B_[k] = R_B_C * normals_C_[k];  // NBVP's camBoundNormals
  GridAccessor acc(grid);
  for (const VoxelKey& m : grid.salient_voxels())
    if (acc.state(m) == VoxelState::kOccupiedSalient)
      salient_.emplace(to_key(m),
                       acc.block(block_of(m))->saliency[static_cast<std::size_t>(local_index(m))]);
}

template <class Visit>
void NbvpOctomapGain::for_each_in_view(const State4& xi, const VoxelKey& lo_key,
                                       const VoxelKey& hi_key, Visit&& visit) const {
  if (!xi.position.allFinite() || !std::isfinite(xi.yaw_rad)) return;
  const double r = tree_->getResolution();
  const double range = config_.camera.max_range_m;
  const Vec3d& o = xi.position;
  const Eigen::Matrix3d R_W_C = camera_rotation(config_.camera, xi.yaw_rad);
  Vec3d normals_W[4];
  for (int j = 0; j < 4; ++j)
    normals_W[j] = R_W_C * normals_C_[j];

  int32_t lo[3], hi[3];
  for (int a = 0; a < 3; ++a) {
    lo[a] = std::max(static_cast<int32_t>(std::ceil((o[a] - range) / r - 0.5)), (&lo_key.x)[a]);
    hi[a] = std::min(static_cast<int32_t>(std::floor((o[a] + range) / r - 0.5)), (&hi_key.x)[a]);
  }
  for (int32_t x = lo[0]; x <= hi[0]; ++x) {
    for (int32_t y = lo[1]; y <= hi[1]; ++y) {
      for (int32_t z = lo[2]; z <= hi[2]; ++z) {
        const Vec3d vec((x + 0.5) * r, (y + 0.5) * r, (z + 0.5) * r);
        const Vec3d dir = vec - o;
        if (dir.norm() > range) continue;
        bool in_fov = true;
        for (int j = 0; j < 4 && in_fov; ++j) {
          if (costs_ == NbvpCosts::kAsReleased) {  // as in RrtTree::gain(), per voxel
            const Vec3d normal = Eigen::AngleAxisd(xi.yaw_rad, Vec3d::UnitZ()) * normals_B_[j];
            in_fov = dir.dot(normal.normalized()) >= 0.0;
          } else {
            in_fov = dir.dot(normals_W[j]) >= 0.0;
          }
        }
        if (in_fov) visit(vec, to_point(vec));
      }
    }
  }
}

ExplorationCounts NbvpOctomapGain::counts(const State4& xi) const {
  ExplorationCounts n;
  const octomap::point3d origin = to_point(xi.position);
  octomap::KeyRay ray;
  for_each_in_view(xi, bounds_min_, bounds_max_, [&](const Vec3d&, const octomap::point3d& target) {
    const octomap::OcTreeNode* node = tree_->search(target);
    std::optional<octomap::KeyRay> fresh;  // getVisibility() builds one per call
    if (costs_ == NbvpCosts::kAsReleased) fresh.emplace();
    // getVisibility(origin, vec, stop_at_unknown_cell = false)
    if (!octree_line_clear(*tree_, origin, target, tree_->coordToKey(target), fresh ? *fresh : ray,
                           false))
      return;
    if (node == nullptr)
      ++n.unknown;
    else if (tree_->isNodeOccupied(node))
      ++n.occupied;
    else
      ++n.free;
  });
  return n;
}

double NbvpOctomapGain::saliency_gain(const State4& xi) const {
  double gain = 0.0;
  const octomap::point3d origin = to_point(xi.position);
  octomap::KeyRay keys;
  for_each_in_view(xi, extent_min_, extent_max_,
                   [&](const Vec3d& vec, const octomap::point3d& target) {
                     const octomap::OcTreeNode* node = tree_->search(target);
                     if (node == nullptr || !tree_->isNodeOccupied(node)) return;
                     const octomap::OcTreeKey target_key = tree_->coordToKey(target);
                     const auto salient = salient_.find(target_key);
                     if (salient == salient_.end()) return;
                     // Unknown and occupied cells block (the released VSEP).
                     if (octree_line_clear(*tree_, origin, target, target_key, keys, true))
                       gain += saliency_term(salient->second, (vec - xi.position).squaredNorm(),
                                             config_.tau, config_.fx, config_.fy);
                   });
  return gain;
}

double NbvpOctomapGain::gain(const State4& xi) const {
  return exploration_volume(counts(xi), config_.weights, tree_->getResolution());
}

}  // namespace vsep::test
