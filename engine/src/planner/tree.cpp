#include "vsep/engine/planner/tree.hpp"

#include <algorithm>
#include <cassert>
#include <limits>

#ifdef __SSE2__
#include <emmintrin.h>
#endif

namespace vsep {

void Tree::reset(const State4& root) {
  nodes_.clear();
  x_.clear(), y_.clear(), z_.clear();
  TreeNode n;
  n.state = root;
  add(n);
}

int32_t Tree::add(const TreeNode& node) {
  nodes_.push_back(node);
  x_.push_back(node.state.position.x());
  y_.push_back(node.state.position.y());
  z_.push_back(node.state.position.z());
  return static_cast<int32_t>(nodes_.size() - 1);
}

void Tree::truncate(std::size_t size) {
  if (size >= nodes_.size()) return;
  nodes_.resize(size);
  x_.resize(size), y_.resize(size), z_.resize(size);
}

int32_t Tree::nearest(const Vec3d& p) const {
#ifndef NDEBUG
  for (std::size_t i = 0; i < nodes_.size(); ++i)
    assert(nodes_[i].state.position == Vec3d(x_[i], y_[i], z_[i]) &&  // not moved since add()
           nodes_[i].state.position.allFinite());
#endif
  const std::size_t n = nodes_.size();
  const double px = p.x(), py = p.y(), pz = p.z();
  auto d2 = [&](std::size_t i) {
    const double dx = x_[i] - px, dy = y_[i] - py, dz = z_[i] - pz;
    return dx * dx + dy * dy + dz * dz;
  };
  constexpr double kInf = std::numeric_limits<double>::infinity();
  double best_d2 = kInf;
  std::size_t best = n, i = 0;
#ifdef __SSE2__
  // Blocks of 8 nodes: the least distance of a block from 4 SSE2 steps of two nodes (the same
  // products and sums per node as the scalar code, with the project's flags: no -mfma, so no
  // contraction into FMAs, which would differ between the two); the first block whose
  // least distance is below every earlier one's holds the answer, the first of its nodes at
  // that distance (its distances recomputed the same way). So: the scan's answer.
  constexpr std::size_t kBlock = 8;
  const __m128d qx = _mm_set1_pd(px), qy = _mm_set1_pd(py), qz = _mm_set1_pd(pz);
  auto pair_d2 = [&](std::size_t j) {
    const __m128d dx = _mm_sub_pd(_mm_loadu_pd(&x_[j]), qx);
    const __m128d dy = _mm_sub_pd(_mm_loadu_pd(&y_[j]), qy);
    const __m128d dz = _mm_sub_pd(_mm_loadu_pd(&z_[j]), qz);
    return _mm_add_pd(_mm_add_pd(_mm_mul_pd(dx, dx), _mm_mul_pd(dy, dy)), _mm_mul_pd(dz, dz));
  };
  std::size_t best_block = n;
  for (; i + kBlock <= n; i += kBlock) {
    const __m128d m = _mm_min_pd(_mm_min_pd(pair_d2(i), pair_d2(i + 2)),
                                 _mm_min_pd(pair_d2(i + 4), pair_d2(i + 6)));
    const double block_min = std::min(_mm_cvtsd_f64(m), _mm_cvtsd_f64(_mm_unpackhi_pd(m, m)));
    if (block_min < best_d2) best_d2 = block_min, best_block = i;
  }
  if (best_block != n) {
    double d[kBlock];
    for (std::size_t j = 0; j < kBlock; j += 2)
      _mm_storeu_pd(&d[j], pair_d2(best_block + j));
    for (std::size_t j = 0; j < kBlock; ++j)
      if (d[j] == best_d2) {
        best = best_block + j;
        break;
      }
  }
#endif
  for (; i < n; ++i) {  // the last nodes of a partial block, or every node without SSE2
    const double d = d2(i);
    if (d < best_d2) best_d2 = d, best = i;
  }
  return best == n ? -1 : static_cast<int32_t>(best);
}

std::vector<int32_t> Tree::path_to(int32_t node) const {
  std::vector<int32_t> path;
  for (int32_t i = node; i >= 0; i = nodes_[static_cast<std::size_t>(i)].parent)
    path.push_back(i);
  std::reverse(path.begin(), path.end());
  return path;
}

}  // namespace vsep
