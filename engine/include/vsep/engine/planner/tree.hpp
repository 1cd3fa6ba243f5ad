#pragma once
// A geometric random tree of robot configurations (RRT, LaValle 1998) as used by both
// planning layers: nodes in a flat vector, parents by index, nearest neighbour by a linear
// scan (trees here hold at most a few thousand nodes, where a scan beats a kd-tree rebuild)
// over a copy of the positions by coordinate, two nodes per SSE2 instruction (four per AVX2
// instruction where the CPU has it).
//
// Positions are finite and must not change after add() (nearest() reads its copy; debug
// builds check). Positions in the world frame (m), yaws in rad, times in s.
// Threading: not synchronised; const members may be called from several threads while no
// thread modifies the tree. Indices stay valid until reset() (truncate() drops its own).

#include <cstdint>
#include <span>
#include <vector>

#include "vsep/kernels/geometry.hpp"

namespace vsep {

struct TreeNode {
  State4 state;
  int32_t parent = -1;    // -1 for the root
  double length_m = 0.0;  // path length from the root, c(σ)
  double time_s = 0.0;    // travel time from the root (motion model)
  double gain = 0.0;      // the node's own viewpoint gain
  double score = 0.0;     // branch score from the root to here
};

class Tree {
 public:
  void reset(const State4& root);
  int32_t add(const TreeNode& node);

  [[nodiscard]] std::size_t size() const { return nodes_.size(); }
  [[nodiscard]] const TreeNode& operator[](std::size_t i) const { return nodes_[i]; }
  [[nodiscard]] TreeNode& operator[](std::size_t i) { return nodes_[i]; }
  [[nodiscard]] std::span<const TreeNode> nodes() const { return nodes_; }

  /// Index of the node nearest to p (squared Euclidean distance in position, summed x, y,
  /// z in that order; ties: lowest index); -1 for an empty tree.
  [[nodiscard]] int32_t nearest(const Vec3d& p) const;
  /// Removes the nodes from index `size` on (their children with them: a child follows
  /// its parent).
  void truncate(std::size_t size);
  /// Node indices from the root to `node`, both included.
  [[nodiscard]] std::vector<int32_t> path_to(int32_t node) const;

  /// nearest() scans four nodes per instruction where the CPU has AVX2 (the default there),
  /// else two (SSE2); both give the same answer. For tests: selects the AVX2 scan (where the
  /// CPU has it) or not, for every tree; returns the previous choice.
  static bool use_avx2(bool on);

 private:
  std::vector<TreeNode> nodes_;
  std::vector<double> x_, y_, z_;  // the nodes' positions, for nearest()
};

}  // namespace vsep
