#include "vsep/engine/planner/tree.hpp"

#include <algorithm>
#include <cassert>
#include <limits>

#ifdef __SSE2__
#include <emmintrin.h>
#endif
#include "vsep/kernels/detail/avx2_switch.hpp"
#ifdef VSEP_HAVE_AVX2_PATHS
#include <immintrin.h>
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

#ifdef VSEP_HAVE_AVX2_PATHS
namespace {

// The SSE2 scan below with four nodes per AVX instruction, on CPUs that have AVX2 (chosen at
// run time; the build targets baseline x86-64). The same products and sums per node, and no
// FMA with the project's flags (-ffp-contract=off), so the same distances and the
// same answer. Blocks of 8 nodes as below: the first block whose least distance is below
// every earlier one's holds it; its 8 distances are kept in block_d2.
__attribute__((target("avx2"))) std::size_t nearest_block_avx2(const double* x, const double* y,
                                                               const double* z, std::size_t n,
                                                               const Vec3d& p, double& best_d2,
                                                               double* block_d2) {
  const __m256d qx = _mm256_set1_pd(p.x()), qy = _mm256_set1_pd(p.y()), qz = _mm256_set1_pd(p.z());
  std::size_t best_block = n;
  for (std::size_t i = 0; i + 8 <= n; i += 8) {
    __m256d d2[2];  // (a lambda would not inherit the function's target)
    for (int h = 0; h < 2; ++h) {
      const std::size_t j = i + 4 * static_cast<std::size_t>(h);
      const __m256d dx = _mm256_sub_pd(_mm256_loadu_pd(x + j), qx);
      const __m256d dy = _mm256_sub_pd(_mm256_loadu_pd(y + j), qy);
      const __m256d dz = _mm256_sub_pd(_mm256_loadu_pd(z + j), qz);
      d2[h] = _mm256_add_pd(_mm256_add_pd(_mm256_mul_pd(dx, dx), _mm256_mul_pd(dy, dy)),
                            _mm256_mul_pd(dz, dz));
    }
    const __m256d m4 = _mm256_min_pd(d2[0], d2[1]);
    const __m128d m2 = _mm_min_pd(_mm256_castpd256_pd128(m4), _mm256_extractf128_pd(m4, 1));
    const double block_min = std::min(_mm_cvtsd_f64(m2), _mm_cvtsd_f64(_mm_unpackhi_pd(m2, m2)));
    if (block_min < best_d2) {
      best_d2 = block_min, best_block = i;
      _mm256_storeu_pd(block_d2, d2[0]);
      _mm256_storeu_pd(block_d2 + 4, d2[1]);
    }
  }
  return best_block;
}

}  // namespace
#endif

namespace {
detail::Avx2Switch g_avx2;
}  // namespace

bool Tree::use_avx2(bool on) {
  return g_avx2.set(on);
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
  // products and sums per node as the scalar code, and with the project's -ffp-contract=off
  // no contraction into FMAs, which could differ between the two); the first block whose
  // least distance is below every earlier one's holds the answer, the first of its nodes at
  // that distance. So: the scan's answer.
  constexpr std::size_t kBlock = 8;
  const __m128d qx = _mm_set1_pd(px), qy = _mm_set1_pd(py), qz = _mm_set1_pd(pz);
  auto pair_d2 = [&](std::size_t j) {
    const __m128d dx = _mm_sub_pd(_mm_loadu_pd(&x_[j]), qx);
    const __m128d dy = _mm_sub_pd(_mm_loadu_pd(&y_[j]), qy);
    const __m128d dz = _mm_sub_pd(_mm_loadu_pd(&z_[j]), qz);
    return _mm_add_pd(_mm_add_pd(_mm_mul_pd(dx, dx), _mm_mul_pd(dy, dy)), _mm_mul_pd(dz, dz));
  };
  // The best block's 8 distances as they were computed, so that the one equal to the block's
  // least is found whatever the compiler contracts (a build with FMA contraction on may fuse
  // two computations of the same distance differently).
  double block_d2[kBlock];
  std::size_t best_block = n;
#ifdef VSEP_HAVE_AVX2_PATHS
  if (g_avx2.on()) {
    best_block = nearest_block_avx2(x_.data(), y_.data(), z_.data(), n, p, best_d2, block_d2);
    i = n - n % kBlock;
  }
#endif
  for (; i + kBlock <= n; i += kBlock) {
    const __m128d d01 = pair_d2(i), d23 = pair_d2(i + 2), d45 = pair_d2(i + 4),
                  d67 = pair_d2(i + 6);
    const __m128d m = _mm_min_pd(_mm_min_pd(d01, d23), _mm_min_pd(d45, d67));
    const double block_min = std::min(_mm_cvtsd_f64(m), _mm_cvtsd_f64(_mm_unpackhi_pd(m, m)));
    if (block_min < best_d2) {
      best_d2 = block_min, best_block = i;
      _mm_storeu_pd(&block_d2[0], d01), _mm_storeu_pd(&block_d2[2], d23);
      _mm_storeu_pd(&block_d2[4], d45), _mm_storeu_pd(&block_d2[6], d67);
    }
  }
  if (best_block != n) {
    for (std::size_t j = 0; j < kBlock; ++j)
      if (block_d2[j] == best_d2) {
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
