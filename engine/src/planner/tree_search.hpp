#pragma once
// The grow / evaluate / score / select loop shared by the planner's three trees (internal):
// T^E (Alg. 1 l. 6–16), T^S (l. 23–35) and the saliency-driven tree T^SD. What differs
// between them is a TreePolicy; the batching (and the overlap of growth and gains) is
// run_batches() (batch_pipeline.hpp).

#include <concepts>
#include <cstdint>
#include <span>
#include <vector>

#include "batch_pipeline.hpp"
#include "iteration.hpp"

namespace vsep::detail {

/// What a tree's search needs to know.
///   sample()                     a target position (the tree's sampling volume);
///   yaw(parent, pos, step)       the yaw of a new vertex at pos, `step` m from parent;
///   admissible(parent, pos, step)  whether the motion may be added (before collision);
///   last_batch(batch, nodes, attempts)  whether no batch follows this one, from positions
///                                and counts only (it sees each batch once, in order);
///   score(tree, node)            the node's branch score from its gain, and the selection;
///   enough(nodes)                after a batch is scored: whether the tree may stop.
template <class P>
concept TreePolicy = requires(P p, Tree& tree, const TreeNode& n, const Vec3d& pos,
                              std::span<const int32_t> batch, int k) {
  { p.sample() } -> std::same_as<Vec3d>;
  { p.yaw(n, pos, 0.0) } -> std::same_as<double>;
  { p.admissible(n, pos, 0.0) } -> std::same_as<bool>;
  { p.last_batch(batch, k, k) } -> std::same_as<bool>;
  p.score(tree, int32_t{0});
  { p.enough(k) } -> std::same_as<bool>;
};

/// How a tree is searched: growth limits, the kind of gain its nodes have, and whether the
/// next batch may grow while the gains of the last are computed (only for a tree whose
/// growth evaluates no gain and whose last_batch() decides alone, without enough()).
struct SearchSpec {
  GrowthLimits growth;
  GainKind gain = GainKind::kExploration;
  double gain_sample_period_s = 0.0;  // saliency gains: edge_views()
  bool overlap = false;
};

/// Grows `tree` batch by batch from `pending` (seeded nodes or none), computes the gains of
/// each batch and lets `policy` score and select, until last_batch(), enough() or the
/// deadline (Alg. 1 l. 6–16 and l. 23–35).
template <TreePolicy Policy>
void grow_evaluate_select(PlanIteration& it, Tree& tree, std::vector<int32_t> pending,
                          const SearchSpec& spec, Policy& policy) {
  int attempts = 0;
  auto sample = [&] { return policy.sample(); };
  auto yaw = [&](const TreeNode& p, const Vec3d& pos, double step) {
    return policy.yaw(p, pos, step);
  };
  auto admissible = [&](const TreeNode& p, const Vec3d& pos, double step) {
    return policy.admissible(p, pos, step);
  };
  run_batches(
      tree, it.batch, spec.gain, it.motion, spec.gain_sample_period_s, spec.overlap, pending,
      [&](std::vector<int32_t>& into) {  // Alg. 1 l. 7 / l. 24
        it.grow(tree, into, spec.growth, attempts, sample, yaw, admissible);
      },
      [&](std::span<const int32_t> batch, int nodes) {
        return policy.last_batch(batch, nodes, attempts);
      },
      [&](std::span<const int32_t> batch) {  // Alg. 1 l. 8–11 / l. 25–33
        for (const int32_t i : batch)
          policy.score(tree, i);
      },
      [&](int nodes) { return policy.enough(nodes) || it.out_of_time(); });  // l. 12–14
}

}  // namespace vsep::detail
