#pragma once
// The planner's three trees as TreePolicies (tree_search.hpp), internal: what each samples,
// how it yaws, what it admits, how it scores and selects, and when it stops.

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <numbers>
#include <span>
#include <vector>

#include "iteration.hpp"
#include "tree_search.hpp"
#include "vsep/engine/planner/branch_gain.hpp"
#include "vsep/engine/planner/planner_config.hpp"

namespace vsep::detail {

inline constexpr double kPi = std::numbers::pi;

/// T^E: uniform in V^E (NBVP's sampling, PlanIteration::sample_V_E()), uniform yaw, scored
/// by the discounted exploration gain; selects the best branch that fits the endurance.
struct ExplorationTree {
  ExplorationTree(PlanIteration& iteration, const ExplorationLayerConfig& config)
      : it(iteration),
        c(config),
        min_gain(config.min_gain_voxels * std::pow(iteration.grid.resolution(), 3)) {}

  [[nodiscard]] SearchSpec spec() const {
    return {
        {c.batch, c.n_max, max_attempts(), c.edge_length_m}, GainKind::kExploration, 0.0, false};
  }
  [[nodiscard]] int max_attempts() const { return 50 * c.n_max; }

  Vec3d sample() { return it.sample_V_E(); }
  double yaw(const TreeNode&, const Vec3d&, double) { return it.rng.uniform(-kPi, kPi); }
  bool admissible(const TreeNode&, const Vec3d&, double) { return true; }
  bool last_batch(std::span<const int32_t>, int nodes, int attempts) const {
    return nodes >= c.n_max || attempts >= max_attempts();  // Alg. 1 l. 12: N_T^E > N_TOT^E
  }
  /// Alg. 1 l. 8–11: the branch gain, and the best admissible node (travel time within t_r).
  void score(Tree& tree, int32_t i) {
    TreeNode& n = tree[static_cast<std::size_t>(i)];
    n.score = exploration_branch_gain(tree[static_cast<std::size_t>(n.parent)].score, n.gain,
                                      n.length_m, c.lambda);
    if (n.time_s > it.t_r) return;  // only branches that fit the endurance
    best_view_gain = std::max(best_view_gain, n.gain);
    if (n.score > best_score) {
      best_score = n.score;
      best = i;
    }
  }
  /// A gain is "found" when some node sees at least min_gain_voxels of unmapped volume
  /// itself: the threshold is on the undiscounted gain, so far-away unexplored regions,
  /// whose branch scores the e^(-λc) discount makes small, still count.
  bool enough(int nodes) const { return nodes >= c.n_min && best_view_gain >= min_gain; }

  PlanIteration& it;
  const ExplorationLayerConfig& c;
  const double min_gain;        // m³
  int32_t best = -1;            // n_best^E (Alg. 1 l. 4; -1: no node beats the root yet)
  double best_score = 0.0;      // g_best^E (l. 3)
  double best_view_gain = 0.0;  // the largest undiscounted gain of an admissible node
};

/// T^S: inside V^S, yaw within the turn ψ̇_max allows, motions that can still reach ξ_RH
/// within d_S^max; a branch is admissible when it reaches the local set S_ξRH and its extra
/// connection to exactly ξ_RH is free and fits (Alg. 1 l. 25–26); scored by eq. (11).
struct SaliencyTree {
  SaliencyTree(PlanIteration& iteration, const Tree& t, const SaliencyLayerConfig& config,
               const State4& goal, double d_S_max_m, double straight_gain)
      : it(iteration),
        tree(t),
        c(config),
        xi_RH(goal),
        d_S_max(d_S_max_m),
        V_S(iteration.root.position, goal.position, d_S_max_m),
        gain_RH(straight_gain),
        best_score(straight_gain) {}

  /// ℓ_S = ℓ'_E; the next batch grows beside the gains when growth evaluates none.
  [[nodiscard]] SearchSpec spec(double l_S) const {
    return {{c.batch, c.n_hard_max, max_attempts(), l_S},
            GainKind::kSaliency,
            c.gain_sample_period_s,
            c.yaw_candidates <= 1};
  }
  [[nodiscard]] int max_attempts() const { return 50 * c.n_hard_max; }
  [[nodiscard]] bool in_local_set(const TreeNode& n) const {  // S_ξRH (Alg. 1 l. 18, l. 25)
    return (n.state.position - xi_RH.position).norm() <= c.local_set_radius_m;
  }

  Vec3d sample() { return V_S.sample(it.rng); }
  /// Within the turn the yaw rate allows over the edge, the best of c.yaw_candidates
  /// stratified yaws by the edge's eq. (11) (one random yaw when 1).
  double yaw(const TreeNode& parent, const Vec3d& pos, double step) {
    const MotionLimits& m = it.motion;
    const double max_turn = std::min(kPi, m.yaw_rate_max_rad_s * step / m.v_t_m_s);
    return wrap_angle(parent.state.yaw_rad +
                      it.best_yaw_offset(parent.state, pos, parent.state.yaw_rad, max_turn,
                                         c.yaw_candidates, false, c.gain_sample_period_s));
  }
  /// A node from which ξ_RH cannot be reached within the length budget is useless.
  bool admissible(const TreeNode& parent, const Vec3d& pos, double step) const {
    return parent.length_m + step + (xi_RH.position - pos).norm() <= d_S_max;
  }
  /// Alg. 1 l. 23: N_T^S < N_max^S or no vertex in S_ξRH yet (capped at n_hard_max).
  bool last_batch(std::span<const int32_t> batch, int nodes, int attempts) {
    for (const int32_t i : batch)
      reached = reached || in_local_set(tree[static_cast<std::size_t>(i)]);
    return (nodes >= c.n_max && reached) || nodes >= c.n_hard_max || attempts >= max_attempts();
  }
  /// Alg. 1 l. 25–32: eq. (11) summed over the branch; the admissible branches' best.
  void score(Tree& t, int32_t i) {
    TreeNode& n = t[static_cast<std::size_t>(i)];
    n.score = saliency_branch_gain(t[static_cast<std::size_t>(n.parent)].score, n.gain);
    if (!in_local_set(n)) return;
    // Admissible: the extra connection to exactly ξ_RH is free and the whole branch fits.
    const double total = n.length_m + (xi_RH.position - n.state.position).norm();
    if (total > d_S_max + 1e-9 || !it.checker.segment_free(n.state.position, xi_RH.position))
      return;
    ++admissible_branches;
    // The last connection ends at ξ_RH: at the vertices that adds ξ_RH's own gain.
    const double period = c.gain_sample_period_s;
    const double last = period > 0.0 ? it.edge_saliency_gain(n.state, xi_RH, period) : gain_RH;
    const double g_alpha = n.score + last;  // l. 28: SaliencyGain(σ_α^S)
    if (g_alpha > best_score) {
      best_score = g_alpha;
      best_branch = t.path_to(i);  // l. 27: ExtractBranch(n_new^S)
    }
  }
  bool enough(int) const { return false; }

  PlanIteration& it;
  const Tree& tree;
  const SaliencyLayerConfig& c;
  const State4 xi_RH;
  const double d_S_max;  // m
  const ProlateSpheroid V_S;
  const double gain_RH;              // eq. (11) of σ_RH^E
  double best_score;                 // g_best^S (Alg. 1 l. 21)
  std::vector<int32_t> best_branch;  // σ^S without ξ_RH; empty: σ_RH^E (l. 22)
  int admissible_branches = 1;       // σ_RH^E included
  bool reached = false;              // a vertex of the tree lies in S_ξRH
};

/// T^SD: uniform in V^E, yaw over the circle, scored by eq. (11); selects the best branch
/// that fits the endurance.
struct SaliencyDrivenTree {
  SaliencyDrivenTree(PlanIteration& iteration, const SaliencyDrivenConfig& config,
                     double gain_sample_period_s)
      : it(iteration), c(config), period(gain_sample_period_s) {}

  [[nodiscard]] SearchSpec spec() const {
    return {
        {c.batch, c.n_max, max_attempts(), c.edge_length_m}, GainKind::kSaliency, period, false};
  }
  [[nodiscard]] int max_attempts() const { return 50 * c.n_max; }

  Vec3d sample() { return it.sample_V_E(); }
  /// The best of c.yaw_candidates stratified over the circle (one random yaw when 1). (k = 1
  /// returns the offset unwrapped, in [-π, π), as the uniform yaw always was; k > 1 stores the
  /// wrapped yaw its gain was evaluated at.) With gain_sample_period_s > 0 a larger turn on a
  /// short edge takes longer and so has more sampled views.
  double yaw(const TreeNode& parent, const Vec3d& pos, double) {
    const double off =
        it.best_yaw_offset(parent.state, pos, 0.0, kPi, c.yaw_candidates, true, period);
    return c.yaw_candidates > 1 ? wrap_angle(off) : off;
  }
  bool admissible(const TreeNode&, const Vec3d&, double) { return true; }
  bool last_batch(std::span<const int32_t>, int nodes, int attempts) const {
    return nodes >= c.n_max || attempts >= max_attempts();
  }
  void score(Tree& tree, int32_t i) {
    TreeNode& n = tree[static_cast<std::size_t>(i)];
    n.score = saliency_branch_gain(tree[static_cast<std::size_t>(n.parent)].score,
                                   n.gain);  // eq. (11) over the branch
    if (n.gain > 0.0 && n.time_s > it.t_r) ++seen_beyond_t_r;
    if (n.time_s <= it.t_r && n.score > best_score) {
      best_score = n.score;
      best = i;
    }
  }
  bool enough(int) const { return false; }

  PlanIteration& it;
  const SaliencyDrivenConfig& c;
  const double period;  // s, edge_views()
  int32_t best = -1;
  double best_score = 0.0;
  int seen_beyond_t_r = 0;  // nodes that see a salient voxel but do not fit the endurance
};

}  // namespace vsep::detail
