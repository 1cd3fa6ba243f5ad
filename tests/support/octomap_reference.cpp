#include "support/octomap_reference.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>

namespace vsep::test {

std::unique_ptr<octomap::OcTree> make_octree(const GridConfig& config) {
  auto tree = std::make_unique<octomap::OcTree>(config.resolution_m);
  const OccupancyParams& o = config.occupancy;
  tree->setProbHit(static_cast<double>(o.prob_hit));
  tree->setProbMiss(static_cast<double>(o.prob_miss));
  tree->setClampingThresMin(static_cast<double>(o.clamp_min));
  tree->setClampingThresMax(static_cast<double>(o.clamp_max));
  tree->setOccupancyThres(static_cast<double>(o.occupied_threshold));
  return tree;
}

void insert_scan_octomap(octomap::OcTree& tree, std::span<const Vec3d> points_W,
                         const Vec3d& origin_W, double max_range_m) {
  octomap::Pointcloud cloud;
  cloud.reserve(points_W.size());
  for (const Vec3d& p : points_W)
    cloud.push_back(static_cast<float>(p.x()), static_cast<float>(p.y()),
                    static_cast<float>(p.z()));
  const octomap::point3d origin(static_cast<float>(origin_W.x()), static_cast<float>(origin_W.y()),
                                static_cast<float>(origin_W.z()));
  tree.insertPointCloud(cloud, origin, max_range_m, /*lazy_eval=*/false, /*discretize=*/false);
}

octomap::OcTreeKey octomap_key(const VoxelKey& k) {
  constexpr int32_t kOffset = 1 << 15;  // OctoMap's tree_max_val at depth 16
  return octomap::OcTreeKey(static_cast<octomap::key_type>(k.x + kOffset),
                            static_cast<octomap::key_type>(k.y + kOffset),
                            static_cast<octomap::key_type>(k.z + kOffset));
}

MapAgreement compare_in_bounds(const VoxelGrid& grid, const octomap::OcTree& tree) {
  MapAgreement m;
  const VoxelKey lo = grid.bounds_min_key(), hi = grid.bounds_max_key();
  for (int32_t z = lo.z; z <= hi.z; ++z)
    for (int32_t y = lo.y; y <= hi.y; ++y)
      for (int32_t x = lo.x; x <= hi.x; ++x) {
        const VoxelKey k{x, y, z};
        const VoxelState ours = grid.state(k);
        const octomap::OcTreeNode* node = tree.search(octomap_key(k));
        const bool ours_known = ours != VoxelState::kUnknown;
        if (!ours_known && node == nullptr) continue;
        ++m.compared;
        const uint64_t agree_before = m.agree;
        if (!ours_known) {
          ++m.only_octomap;
        } else if (node == nullptr) {
          ++m.only_vsep;
        } else {
          const bool ours_occ = is_occupied(ours), theirs_occ = tree.isNodeOccupied(node);
          const VoxelBlock* b = grid.find_block(block_of(k));
          const double d = std::abs(static_cast<double>(b->log_odds[local_index(k)]) -
                                    static_cast<double>(node->getLogOdds()));
          m.max_log_odds_difference = std::max(m.max_log_odds_difference, d);
          m.log_odds_differ += d > 0.0 ? 1 : 0;
          if (ours_occ == theirs_occ)
            ++m.agree;
          else
            ++(ours_occ ? m.occupied_vs_free : m.free_vs_occupied);
        }
        if (m.agree == agree_before && m.first_differences.size() < 10)
          m.first_differences.push_back(k);
      }
  return m;
}

std::string MapAgreement::summary() const {
  std::ostringstream os;
  os.precision(6);
  os << "agreement " << 100.0 * fraction() << " % of " << compared
     << " voxels known to either map (only vsep " << only_vsep << ", only OctoMap " << only_octomap
     << ", vsep free / OctoMap occupied " << free_vs_occupied << ", vsep occupied / OctoMap free "
     << occupied_vs_free << "); log-odds differ in " << log_odds_differ
     << " of the voxels both know (max |difference| " << max_log_odds_difference << ")";
  for (const VoxelKey& k : first_differences)
    os << "\n    differs: voxel " << k.x << " " << k.y << " " << k.z;
  return os.str();
}

}  // namespace vsep::test
