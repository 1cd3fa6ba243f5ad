#pragma once
// The production GainSource: the kernels' GainEvaluator over one map.

#include "vsep/engine/planner/gain_source.hpp"
#include "vsep/kernels/gains.hpp"
#include "vsep/kernels/voxel_grid.hpp"

namespace vsep {

/// Lifetime: keeps references to the evaluator and the grid, which must outlive it and must
/// not change while it is used. Construct one per planning iteration: it prepares the grid
/// once (PreparedGrid, a dense copy of the voxel classes) for all the batches of the plan.
class KernelGainSource final : public GainSource {
 public:
  KernelGainSource(const GainEvaluator& evaluator, const VoxelGrid& grid)
      : eval_(&evaluator), grid_(&grid), prepared_(grid) {}

  void exploration_gains(std::span<const State4> views, std::span<double> out) const override {
    eval_->exploration_gains(prepared_, views, out);
  }
  void saliency_gains(std::span<const State4> views, std::span<double> out) const override {
    eval_->saliency_gains(prepared_, views, out);
  }
  [[nodiscard]] bool any_salient() const override { return !grid_->salient_voxels().empty(); }

 private:
  const GainEvaluator* eval_;
  const VoxelGrid* grid_;
  PreparedGrid prepared_;
};

}  // namespace vsep
