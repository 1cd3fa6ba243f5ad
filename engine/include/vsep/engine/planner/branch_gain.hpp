#pragma once
// The branch scores of the planner's trees: a node's score is its parent's plus its own
// viewpoint gain, discounted in the exploration tree.
//
// Exploration tree T^E (paper §IV-B.1, ExplorationGain(n_k), NBVP's discount):
//   ExplorationGain(n_k) = ExplorationGain(n_{k-1}) + Visible(M, ξ_k) · e^(−λ c)
// with c the path length from the root to n_k in metres (NBVP discounts by the length of
// the whole branch, the paper writes the edge σ_{k-1,k}; we keep NBVP's), λ in 1/m, gains
// in m³ of unmapped volume.
//
// Saliency trees T^S and T^SD, eq. (11): the saliency gain of a branch is the sum over its
// vertices of their viewpoint gains (unitless; the sum of S_m e^(−τ f_m)).
//
// Pure and inline: the planner and its tests evaluate the same operations in the same order.

#include <cmath>

namespace vsep {

/// ExplorationGain(n_k) from ExplorationGain(n_{k-1}) = `parent_score`, the node's own
/// viewpoint gain and the path length c from the root (§IV-B.1).
[[nodiscard]] inline double exploration_branch_gain(double parent_score, double node_gain,
                                                    double path_length_m, double lambda) {
  return parent_score + node_gain * std::exp(-lambda * path_length_m);
}

/// SaliencyGain of the branch to a vertex from that of its parent's branch, eq. (11).
[[nodiscard]] inline double saliency_branch_gain(double parent_score, double node_gain) {
  return parent_score + node_gain;
}

}  // namespace vsep
