#pragma once
// The batches of a planner tree (internal): the gains of a batch of new nodes in one call of
// the GainSource, and the loop that grows, evaluates and scores batches until a stop rule,
// optionally growing the next batch while the gains of the last one are computed.
//
// Threading contract. Everything here runs on the planner's thread, except
// GainBatch::compute(), which run_batches() may run on a TBB worker while the planner's
// thread grows the next batch (`overlap`). compute() reads and writes only the batch's own
// views and values and calls the GainSource (const; one caller at a time, gain_source.hpp);
// the growth beside it reads the grid and the tree, adds nodes to the tree and draws random
// numbers, and must not touch the GainBatch or evaluate any gain. The gains are stored and
// the batch scored only after both have finished, in batch order, so the trees, the random
// draws and the scores are those of one batch after the other, for any thread count.
//
// Deadline (and any stop rule): checked after a batch is scored, as without overlap. When it
// stops the loop, the batch grown beside the last gains is taken back (Tree::truncate), so
// the tree is the one the sequential loop would have grown. Random draws and attempts spent
// on it are not given back: nothing after the loop in the same iteration draws from the
// generator (planner.cpp).
//
// Lifetime: a GainBatch keeps a reference to its GainSource, which must outlive it.

#include <cstdint>
#include <functional>
#include <span>
#include <vector>

#include "vsep/engine/motion.hpp"
#include "vsep/engine/planner/gain_source.hpp"
#include "vsep/engine/planner/tree.hpp"

namespace vsep::detail {

enum class GainKind : uint8_t { kExploration, kSaliency };

/// Appends the views at which eq. (11) is evaluated for the edge a → b and returns their
/// number: b alone (sample_period_s = 0), or the states every sample_period_s of travel
/// with b last.
int edge_views(const State4& a, const State4& b, const MotionLimits& motion, double sample_period_s,
               std::vector<State4>& views);

/// sums[j] = the sum of the counts[j] consecutive values of group j, groups in order.
void sum_groups(const std::vector<int>& counts, const std::vector<double>& values,
                std::vector<double>& sums);

/// The viewpoint gains of a batch of new nodes into their TreeNode::gain: prepare(),
/// compute(), store(). An exploration gain is that of the node's state; a saliency gain
/// that of the edge from its parent (edge_views()).
class GainBatch {
 public:
  explicit GainBatch(const GainSource& gains) : gains_(&gains) {}

  /// Collects the views of the `pending` nodes (planner thread).
  void prepare(const Tree& tree, std::span<const int32_t> pending, GainKind kind,
               const MotionLimits& motion, double sample_period_s);
  /// One batched (internally parallel) call of the GainSource; any one thread.
  void compute();
  /// Writes the sum of each node's view gains into its `gain` (planner thread).
  void store(Tree& tree, std::span<const int32_t> pending);

 private:
  const GainSource* gains_;
  GainKind kind_ = GainKind::kExploration;
  std::vector<State4> views_;
  std::vector<double> values_;
  std::vector<int> counts_;   // views per pending node
  std::vector<double> sums_;  // gain per pending node
};

/// batch.compute() on a TBB task while grow_next() runs on the calling thread; returns when
/// both are done (an exception from grow_next() is rethrown after the task has finished).
void compute_beside(GainBatch& batch, const std::function<void()>& grow_next);

/// The batch loop shared by the planner's trees, from an empty or seeded `pending`:
///
///   grow(pending); while pending is not empty:
///     last = last_batch(pending, nodes)   // from positions and counts only
///     gains of pending (the next batch grown beside them when `overlap` and not last)
///     score(pending); if last or stop(nodes): stop (taking back a batch grown beside)
///     grow the next batch (unless grown beside) and make it pending
///
/// `nodes` is the tree's node count besides the root before the next batch is grown.
/// grow(std::vector<int32_t>& into) appends the new nodes' indices; score(span) scores the
/// batch after its gains are stored; stop(int nodes) may use the scores (it is evaluated
/// only when last is false, so it may have side effects such as noting the deadline).
template <class Grow, class LastBatch, class Score, class Stop>
void run_batches(Tree& tree, GainBatch& batch, GainKind kind, const MotionLimits& motion,
                 double sample_period_s, bool overlap, std::vector<int32_t>& pending, Grow&& grow,
                 LastBatch&& last_batch, Score&& score, Stop&& stop) {
  std::vector<int32_t> next;
  grow(pending);
  while (!pending.empty()) {
    const int nodes = static_cast<int>(tree.size()) - 1;
    const bool last = last_batch(std::span<const int32_t>(pending), nodes);
    const std::size_t grown = tree.size();  // the nodes before the next batch
    batch.prepare(tree, pending, kind, motion, sample_period_s);
    const bool beside = overlap && !last;
    if (beside)
      compute_beside(batch, [&] { grow(next); });
    else
      batch.compute();
    batch.store(tree, pending);
    score(std::span<const int32_t>(pending));
    if (last || stop(nodes)) {
      tree.truncate(grown);  // no batch after the stop: what the sequential loop grew
      break;
    }
    if (!beside) grow(next);
    pending.swap(next);
    next.clear();
  }
}

}  // namespace vsep::detail
