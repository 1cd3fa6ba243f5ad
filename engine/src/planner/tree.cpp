#include "vsep/engine/planner/tree.hpp"

#include <algorithm>
#include <limits>

namespace vsep {

void Tree::reset(const State4& root) {
  nodes_.clear();
  TreeNode n;
  n.state = root;
  nodes_.push_back(n);
}

int32_t Tree::add(const TreeNode& node) {
  nodes_.push_back(node);
  return static_cast<int32_t>(nodes_.size() - 1);
}

int32_t Tree::nearest(const Vec3d& p) const {
  int32_t best = -1;
  double best_d2 = std::numeric_limits<double>::infinity();
  for (std::size_t i = 0; i < nodes_.size(); ++i) {
    const double d2 = (nodes_[i].state.position - p).squaredNorm();
    if (d2 < best_d2) {
      best_d2 = d2;
      best = static_cast<int32_t>(i);
    }
  }
  return best;
}

std::vector<int32_t> Tree::path_to(int32_t node) const {
  std::vector<int32_t> path;
  for (int32_t i = node; i >= 0; i = nodes_[static_cast<std::size_t>(i)].parent)
    path.push_back(i);
  std::reverse(path.begin(), path.end());
  return path;
}

}  // namespace vsep
