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

int32_t Tree::nearest(const Vec3d& p) const {
#ifndef NDEBUG
  for (std::size_t i = 0; i < nodes_.size(); ++i)
    assert(nodes_[i].state.position == Vec3d(x_[i], y_[i], z_[i]));  // not moved since add()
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
  // Two lanes, even and odd indices, each keeping its first minimum (strict <) and its index
  // (as a double, exact below 2^53); then the lesser, the lower index on a tie: the scan's
  // answer, with the same products and sums per node (no FMA in SSE2).
  if (n >= 2) {
    const __m128d qx = _mm_set1_pd(px), qy = _mm_set1_pd(py), qz = _mm_set1_pd(pz);
    __m128d lane_d2 = _mm_set1_pd(kInf);
    __m128d lane_i = _mm_setzero_pd(), idx = _mm_set_pd(1.0, 0.0);
    const __m128d two = _mm_set1_pd(2.0);
    for (; i + 1 < n; i += 2) {
      const __m128d dx = _mm_sub_pd(_mm_loadu_pd(&x_[i]), qx);
      const __m128d dy = _mm_sub_pd(_mm_loadu_pd(&y_[i]), qy);
      const __m128d dz = _mm_sub_pd(_mm_loadu_pd(&z_[i]), qz);
      const __m128d d =
          _mm_add_pd(_mm_add_pd(_mm_mul_pd(dx, dx), _mm_mul_pd(dy, dy)), _mm_mul_pd(dz, dz));
      const __m128d less = _mm_cmplt_pd(d, lane_d2);
      lane_d2 = _mm_or_pd(_mm_and_pd(less, d), _mm_andnot_pd(less, lane_d2));
      lane_i = _mm_or_pd(_mm_and_pd(less, idx), _mm_andnot_pd(less, lane_i));
      idx = _mm_add_pd(idx, two);
    }
    double ld[2], li[2];
    _mm_storeu_pd(ld, lane_d2);
    _mm_storeu_pd(li, lane_i);
    for (int l = 0; l < 2; ++l) {
      const auto li_l = static_cast<std::size_t>(li[l]);
      const bool found = ld[l] < kInf;  // the lane kept a node (it starts at inf, takes <)
      if (found && (ld[l] < best_d2 || (ld[l] == best_d2 && li_l < best)))
        best_d2 = ld[l], best = li_l;
    }
  }
#endif
  for (; i < n; ++i) {  // the rest (an odd last node), or every node without SSE2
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
