#pragma once
// What the planning layers need from the gain kernels: batched viewpoint gains on one
// consistent map. The production source wraps the kernels' GainEvaluator over a map
// snapshot; tests and extensions can provide their own.
//
// Implementations must be deterministic and independent of the thread count. The planner
// calls them from one thread at a time (they may parallelise internally), but not always
// from its own: the saliency layer calls saliency_gains() from a TBB task, on a worker thread,
// while the planner's thread grows the tree, reading the grid (const) and drawing random
// numbers.

#include <span>

#include "vsep/kernels/geometry.hpp"

namespace vsep {

class GainSource {
 public:
  virtual ~GainSource() = default;
  /// Exploration gain of each viewpoint (m³ of visible unmapped space, weighted).
  virtual void exploration_gains(std::span<const State4> views, std::span<double> out) const = 0;
  /// Saliency gain of each viewpoint: the inner sum of eq. (11) for one vertex.
  virtual void saliency_gains(std::span<const State4> views, std::span<double> out) const = 0;
  /// Whether any voxel is salient (not inhibited) — the saliency-driven phase ends when none is.
  [[nodiscard]] virtual bool any_salient() const = 0;
};

}  // namespace vsep
