#include "batch_pipeline.hpp"

#include <tbb/task_group.h>

#include <algorithm>
#include <cmath>

namespace vsep::detail {

int edge_views(const State4& a, const State4& b, const MotionLimits& motion, double sample_period_s,
               std::vector<State4>& views) {
  int k = 1;
  if (sample_period_s > 0.0)
    k = std::max(1,
                 static_cast<int>(std::ceil(travel_time_s(a, b, motion) / sample_period_s - 1e-9)));
  for (int i = 1; i <= k; ++i)
    views.push_back(i == k ? b : interpolate(a, b, static_cast<double>(i) / k));
  return k;
}

void sum_groups(const std::vector<int>& counts, const std::vector<double>& values,
                std::vector<double>& sums) {
  sums.assign(counts.size(), 0.0);
  std::size_t v = 0;
  for (std::size_t j = 0; j < counts.size(); ++j)
    for (int k = 0; k < counts[j]; ++k)
      sums[j] += values[v++];
}

void GainBatch::prepare(const Tree& tree, std::span<const int32_t> pending, GainKind kind,
                        const MotionLimits& motion, double sample_period_s) {
  kind_ = kind;
  views_.clear();
  counts_.clear();
  for (const int32_t i : pending) {
    const TreeNode& n = tree[static_cast<std::size_t>(i)];
    if (kind == GainKind::kExploration) {
      views_.push_back(n.state);
      counts_.push_back(1);
    } else {
      counts_.push_back(edge_views(tree[static_cast<std::size_t>(n.parent)].state, n.state, motion,
                                   sample_period_s, views_));
    }
  }
  values_.assign(views_.size(), 0.0);
}

void GainBatch::compute() {
  if (kind_ == GainKind::kExploration)
    gains_->exploration_gains(views_, values_);
  else
    gains_->saliency_gains(views_, values_);
}

void GainBatch::store(Tree& tree, std::span<const int32_t> pending) {
  sum_groups(counts_, values_, sums_);
  for (std::size_t j = 0; j < pending.size(); ++j)
    tree[static_cast<std::size_t>(pending[j])].gain = sums_[j];
}

void compute_beside(GainBatch& batch, const std::function<void()>& grow_next) {
  tbb::task_group beside;
  beside.run([&] { batch.compute(); });
  try {
    grow_next();
  } catch (...) {
    beside.wait();
    throw;
  }
  beside.wait();
}

}  // namespace vsep::detail
