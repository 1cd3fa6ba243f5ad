#include "iteration.hpp"

#include <algorithm>

namespace vsep::detail {

namespace {

Aabb shrink(const Aabb& box, const Vec3d& half) {
  Aabb b{box.min + half, box.max - half};
  for (int a = 0; a < 3; ++a)
    if (b.min[a] > b.max[a]) b.min[a] = b.max[a] = box.center()[a];
  return b;
}

}  // namespace

PlanIteration::PlanIteration(const VoxelGrid& grid_, const GainSource& gains_, const State4& root_,
                             double t_r_, Deadline deadline_, const PlannerConfig& config,
                             uint64_t seed)
    : grid(grid_),
      gains(gains_),
      motion(config.motion),
      root(root_),
      t_r(t_r_),
      deadline(deadline_),
      checker(grid_, config.collision, root_.position),
      rng(seed),
      sample_box(shrink(grid_.bounds(), 0.5 * config.collision.box_size_m)),
      batch(gains_) {}

std::vector<int32_t> PlanIteration::seed(Tree& tree, std::vector<State4>& memory,
                                         double edge_length_m) {
  std::vector<int32_t> seeded;
  for (const State4& s : memory) {
    const double yaw = s.yaw_rad;
    if (const auto n = extend(
            tree, s.position, edge_length_m, checker, motion,
            [yaw](const TreeNode&, const Vec3d&, double) { return yaw; }, any_motion))
      seeded.push_back(*n);
  }
  memory.clear();
  return seeded;
}

double PlanIteration::edge_saliency_gain(const State4& a, const State4& b, double sample_period_s) {
  views_.clear();
  edge_views(a, b, motion, sample_period_s, views_);
  values_.assign(views_.size(), 0.0);
  gains.saliency_gains(views_, values_);
  double g = 0.0;
  for (const double x : values_)
    g += x;
  return g;
}

// Ties are the rule, not the exception: eq. (11) depends on the yaw only through which voxels
// are in the frustum, so neighbouring candidates that see the same voxels score the same. Of
// the longest run of adjacent best candidates (`circular`: the run may wrap around, as on the
// full circle) the middle one is taken, a random one of the two middle ones for an even run,
// so that the salient voxels end up in the middle of the view and not at one edge of it.
double PlanIteration::best_yaw_offset(const State4& parent, const Vec3d& pos, double center,
                                      double half, int k, bool circular, double sample_period_s) {
  const double u = rng.uniform();
  auto offset = [&](int i) { return -half + (2.0 * half) * ((i + u) / k); };
  if (k <= 1) return offset(0);
  views_.clear();
  counts_.clear();
  for (int i = 0; i < k; ++i)
    counts_.push_back(
        edge_views(parent, {pos, wrap_angle(center + offset(i))}, motion, sample_period_s, views_));
  values_.assign(views_.size(), 0.0);
  gains.saliency_gains(views_, values_);
  sum_groups(counts_, values_, cand_gains_);
  const double best_g = *std::max_element(cand_gains_.begin(), cand_gains_.end());
  if (!(best_g > 0.0)) return offset(std::min(k - 1, static_cast<int>(rng.uniform() * k)));
  // Indices run over [0, 2k) below: the scan of a circle starts anywhere in [0, k).
  auto is_best = [&](int i) { return cand_gains_[static_cast<std::size_t>(i % k)] >= best_g; };
  // Scan from a candidate that is not best (on a circle), so that no run is cut in two.
  int first = 0;
  if (circular)
    while (first < k && is_best(first))
      ++first;
  if (first == k) first = 0;  // every candidate is best: one run, the whole circle
  int run_start = -1, run_len = 0;
  for (int i = first; i < first + k;) {
    if (!is_best(i)) {
      ++i;
      continue;
    }
    int j = i;
    while (j < first + k && is_best(j))
      ++j;
    if (j - i > run_len) {
      run_start = i;
      run_len = j - i;
    }
    i = j;
  }
  int mid = run_start + (run_len - 1) / 2;
  if (run_len % 2 == 0 && rng.uniform() < 0.5) ++mid;
  return offset(mid % k);
}

}  // namespace vsep::detail
