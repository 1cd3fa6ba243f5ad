#include "vsep/engine/planner/planner.hpp"

#include <algorithm>
#include <cmath>
#include <exception>
#include <numbers>
#include <stdexcept>
#include <utility>

#include "../stopwatch.hpp"
#include "iteration.hpp"
#include "tree_policies.hpp"
#include "tree_search.hpp"
#include "vsep/engine/planner/gaze.hpp"

namespace vsep {

using detail::ms_since;
using detail::PlanIteration;

namespace {

[[noreturn]] void bad(const std::string& what) {
  throw std::invalid_argument("PlannerConfig: " + what);
}

/// splitmix64: decorrelates the per-iteration seeds.
uint64_t mix_seed(uint64_t seed, uint64_t iteration) {
  uint64_t z = seed + 0x9E3779B97F4A7C15ULL * (iteration + 1);
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ULL;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBULL;
  return z ^ (z >> 31);
}

/// Rejects a state or time the planner cannot start from (with its status in `out`).
bool reject_input(const VoxelGrid& grid, const State4& state, double mission_time_s, double t_r,
                  PlanResult& out) {
  if (!state.position.allFinite() || !std::isfinite(state.yaw_rad) ||
      !std::isfinite(mission_time_s)) {
    out.status = PlanStatus::kInvalidInput;
    out.message = "state or mission time is not finite";
  } else if (!grid.bounds().contains(state.position)) {
    out.status = PlanStatus::kInvalidInput;
    out.message = "the robot is outside the exploration bounds";
  } else if (t_r <= 0.0) {
    out.status = PlanStatus::kMissionOver;
    out.message = "endurance spent";
    out.endurance_limited = true;
  } else {
    return false;
  }
  return true;
}

/// Alg. 1 l. 17, ExtractBestPathSegment(n_best): the path from the root to the first vertex
/// of the best branch (σ_RH, ending at n_RH, ξ_RH); the rest of the branch is appended to
/// `memory`, the seed of the next iteration's tree.
std::vector<State4> extract_best_segment(const Tree& tree, int32_t best, const State4& root,
                                         std::vector<State4>& memory) {
  const std::vector<int32_t> branch = tree.path_to(best);
  for (std::size_t j = 2; j < branch.size(); ++j)
    memory.push_back(tree[static_cast<std::size_t>(branch[j])].state);
  return {root, tree[static_cast<std::size_t>(branch[1])].state};
}

/// The yaw at xi's position that sees the most unmapped volume among k yaws evenly spaced on
/// the circle from xi's own (ties keep the earlier; k = 1 returns xi's yaw unevaluated), among
/// those that keep the flight from the root within the remaining endurance t_r (xi's own did).
/// Only the yaw changes: a collision box is the same at every yaw, and travel_time_s()
/// accounts for a longer turn.
double best_goal_yaw(PlanIteration& it, const State4& xi, int k, const MotionLimits& m) {
  if (k <= 1) return xi.yaw_rad;
  std::vector<State4> views(static_cast<std::size_t>(k), xi);
  for (int j = 1; j < k; ++j)
    views[static_cast<std::size_t>(j)].yaw_rad =
        wrap_angle(xi.yaw_rad + 2.0 * std::numbers::pi * j / k);
  std::vector<double> gain(views.size(), 0.0);
  it.gains.exploration_gains(views, gain);
  std::size_t best = 0;
  for (std::size_t j = 1; j < views.size(); ++j)  // a yaw whose turn outlasts t_r is not taken
    if (gain[j] > gain[best] && travel_time_s(it.root, views[j], m) <= it.t_r) best = j;
  return views[best].yaw_rad;
}

/// Alg. 1 l. 36, σ^S: the best branch of T^S and the extra connection to exactly ξ_RH.
std::vector<State4> branch_to_goal(const Tree& tree, const std::vector<int32_t>& branch,
                                   const State4& xi_RH) {
  std::vector<State4> path;
  for (const int32_t i : branch)
    path.push_back(tree[static_cast<std::size_t>(i)].state);
  path.push_back(xi_RH);
  return path;
}

/// Why T^E has no path to offer, or whether exploration is done (§IV-B.1: "If no positive
/// gain can be found, the exploration process is terminated"); false when it has one.
bool exploration_failed(const Tree& tree, const detail::ExplorationTree& e, PlanIteration& it,
                        PlanResult& out) {
  if (e.best < 0) {
    const bool any_gain = std::any_of(tree.nodes().begin() + 1, tree.nodes().end(),
                                      [](const TreeNode& n) { return n.score > 0.0; });
    if (tree.size() <= 1) {
      out.status = it.deadline_hit ? PlanStatus::kDeadlineBestSoFar : PlanStatus::kNoAdmissiblePath;
      out.message = "no collision-free motion from the current state";
    } else if (any_gain) {
      out.status = PlanStatus::kNoAdmissiblePath;
      out.message = "no branch with gain fits the remaining endurance";
      it.gain_out_of_reach = true;
    } else {
      out.status = it.deadline_hit ? PlanStatus::kDeadlineBestSoFar : PlanStatus::kExplorationDone;
      out.message = "no positive exploration gain";
    }
    return true;
  }
  if (e.best_view_gain < e.min_gain && !it.deadline_hit) {
    out.status = PlanStatus::kExplorationDone;
    out.message = "no node sees min_gain_voxels of unmapped volume";
    return true;
  }
  return false;
}

}  // namespace

void validate(const PlannerConfig& c) {
  const auto& e = c.exploration;
  if (e.n_min < 1 || e.n_max < e.n_min) bad("exploration: need 1 <= n_min <= n_max");
  if (!(e.edge_length_m > 0.0) || !std::isfinite(e.edge_length_m))
    bad("exploration.edge_length_m must be > 0");
  if (!(e.lambda >= 0.0) || !std::isfinite(e.lambda)) bad("exploration.lambda must be >= 0");
  if (!(e.min_gain_voxels >= 0.0)) bad("exploration.min_gain_voxels must be >= 0");
  if (e.goal_yaw_candidates < 1 || e.goal_yaw_candidates > 360)
    bad("exploration.goal_yaw_candidates must be in [1, 360]");
  if (e.batch < 1) bad("exploration.batch must be >= 1");
  const auto& s = c.saliency;
  if (s.n_max < 1 || s.n_hard_max < s.n_max) bad("saliency: need 1 <= n_max <= n_hard_max");
  if (!(s.local_set_radius_m > 0.0)) bad("saliency.local_set_radius_m must be > 0");
  if (!(s.min_edge_length_m > 0.0)) bad("saliency.min_edge_length_m must be > 0");
  if (s.batch < 1) bad("saliency.batch must be >= 1");
  if (s.yaw_candidates < 1 || s.yaw_candidates > 360)
    bad("saliency.yaw_candidates must be in [1, 360]");
  // 0, or a period that keeps the views per edge bounded (a period of 1e-300 s asked for more
  // views than an int holds: found by fuzzing).
  if (!(s.gain_sample_period_s == 0.0 ||
        (s.gain_sample_period_s >= 0.05 && std::isfinite(s.gain_sample_period_s))))
    bad("saliency.gain_sample_period_s must be 0 or finite and >= 0.05 s");
  validate(s.budget);
  const auto& d = c.saliency_driven;
  if (!(d.start_explored_fraction > 0.0 && d.start_explored_fraction <= 1.0))
    bad("saliency_driven.start_explored_fraction must be in (0, 1]");
  if (d.n_max < 1 || d.batch < 1 || !(d.edge_length_m > 0.0))
    bad("saliency_driven: n_max, batch, edge_length_m must be positive");
  if (d.yaw_candidates < 1 || d.yaw_candidates > 360)
    bad("saliency_driven.yaw_candidates must be in [1, 360]");
  validate(c.gaze);
  if (!(c.endurance_s > 0.0) || !std::isfinite(c.endurance_s)) bad("endurance_s must be > 0");
  validate(c.collision);
  c.motion.validate();
}

const char* to_string(PlanStatus s) {
  switch (s) {
    case PlanStatus::kPathFound:
      return "path found";
    case PlanStatus::kDeadlineBestSoFar:
      return "deadline hit, best so far";
    case PlanStatus::kNoAdmissiblePath:
      return "no admissible path";
    case PlanStatus::kExplorationDone:
      return "exploration done";
    case PlanStatus::kMissionOver:
      return "mission over";
    case PlanStatus::kInvalidInput:
      return "invalid input";
    case PlanStatus::kInternalError:
      return "internal error";
  }
  return "?";
}

const char* to_string(PlanPhase p) {
  return p == PlanPhase::kExploration ? "exploration" : "saliency-driven";
}

Planner::Planner(const PlannerConfig& config) : config_(config), budget_(config.saliency.budget) {
  validate(config_);
}

void Planner::reset() {
  branch_memory_.clear();
  saliency_branch_memory_.clear();
  budget_.reset();
  iteration_ = 0;
  phase_ = PlanPhase::kExploration;
}

PlanResult Planner::plan(const VoxelGrid& grid, const GainSource& gains, const State4& state,
                         double mission_time_s, Deadline deadline) noexcept {
  const auto t0 = SteadyClock::now();
  PlanResult out;
  out.phase = phase_;
  try {
    const double t_r = config_.endurance_s - mission_time_s;  // remaining endurance
    if (reject_input(grid, state, mission_time_s, t_r, out)) return out;
    // Alg. 1 l. 1: ξ_0, and this iteration's random generator.
    PlanIteration it(grid, gains, {state.position, wrap_angle(state.yaw_rad)}, t_r, deadline,
                     config_, mix_seed(config_.seed, iteration_));
    ++iteration_;
    budget_.record(mission_time_s, grid.explored_fraction());  // e_rate of eq. (10)
    if (phase_ == PlanPhase::kExploration) plan_exploration_phase(it, out);
    if (phase_ == PlanPhase::kSaliencyDriven) {
      const auto ts = SteadyClock::now();
      plan_saliency_driven(it, out);
      out.timings.saliency_ms = ms_since(ts);
    }
    if (config_.mode == PlannerMode::kVsep && out.has_path()) look_along_path(it, out);
    out.phase = phase_;
    if (it.deadline_hit && out.has_path()) out.status = PlanStatus::kDeadlineBestSoFar;
  } catch (const std::exception& e) {
    out = PlanResult{};
    out.status = PlanStatus::kInternalError;
    out.message = e.what();
  } catch (...) {
    out = PlanResult{};
    out.status = PlanStatus::kInternalError;
    out.message = "unknown exception";
  }
  out.timings.total_ms = ms_since(t0);
  return out;
}

void Planner::plan_exploration_phase(PlanIteration& it, PlanResult& out) {
  plan_exploration(it, out);  // Alg. 1 l. 2–17
  // Exploration is over when no gain is left, or (VSEP) when ε reaches the threshold or
  // what is left cannot be reached within the remaining endurance: the rest of it then
  // goes to re-observing salient voxels instead of hovering.
  const bool vsep = config_.mode == PlannerMode::kVsep;
  const bool done =
      out.status == PlanStatus::kExplorationDone ||
      (vsep && (it.gain_out_of_reach ||
                it.grid.explored_fraction() >= config_.saliency_driven.start_explored_fraction));
  if (done && vsep) {
    phase_ = PlanPhase::kSaliencyDriven;
    out.path.clear();
  } else if (!vsep && it.gain_out_of_reach && !it.deadline_hit) {
    // NBVP has nothing else to do: the mission is over, ended by the endurance (found by
    // vsep campaign: missions hovered until they counted as stalled instead). A tree the
    // deadline cut short decides nothing.
    out.status = PlanStatus::kMissionOver;
    out.endurance_limited = true;
    out.message = "the unexplored space left is beyond the endurance left";
  } else if (vsep && out.has_path()) {
    const auto ts = SteadyClock::now();
    plan_saliency_layer(it, out);  // Alg. 1 l. 18–36
    out.timings.saliency_ms = ms_since(ts);
  }
}

// --- first layer: exploration (NBVP) -----------------------------------------------------

void Planner::plan_exploration(PlanIteration& it, PlanResult& out) {
  const auto t0 = SteadyClock::now();
  const ExplorationLayerConfig& c = config_.exploration;
  Tree& tree = out.exploration_tree;
  tree.reset(it.root);                         // Alg. 1 l. 2: T^E rooted at ξ_0
  detail::ExplorationTree exploration(it, c);  // l. 3–4: g_best^E = 0, n_best^E
  // l. 5: NBVP's re-use: the remainder of the previous best branch seeds the tree (its yaws
  // kept), then l. 6–16: grow, ExplorationGain of each batch, best node, N_TOT^E.
  std::vector<int32_t> seeded = it.seed(tree, branch_memory_, c.edge_length_m);
  detail::grow_evaluate_select(it, tree, std::move(seeded), exploration.spec(), exploration);
  out.timings.exploration_ms = ms_since(t0);
  out.exploration_gain = exploration.best_score;
  out.best_exploration_node = exploration.best;
  if (exploration_failed(tree, exploration, it, out)) return;
  // l. 17: σ_RH^E, n_RH^E, ξ_RH; the rest of the branch seeds the next iteration.
  out.path = extract_best_segment(tree, exploration.best, it.root, branch_memory_);
  out.path[1].yaw_rad = best_goal_yaw(it, out.path[1], c.goal_yaw_candidates, config_.motion);
  out.t_E_s = travel_time_s(out.path[0], out.path[1], config_.motion);
  out.status = PlanStatus::kPathFound;
}

// --- second layer: saliency-aware path to ξ_RH -------------------------------------------

double Planner::saliency_length_budget(const PlanIteration& it, const State4& xi_0,
                                       const State4& xi_RH, PlanResult& out) const {
  const SaliencyLayerConfig& c = config_.saliency;
  const double eps = it.grid.explored_fraction();
  out.t_E_s = travel_time_s(xi_0, xi_RH, config_.motion);
  out.zeta = c.budget.mode == TimeBudgetConfig::Mode::kAdaptive ? budget_.zeta(it.t_r, eps) : 0.0;
  out.t_S_max_s = budget_.max_time_s(out.t_E_s, it.t_r, eps);  // eq. (10)
  // d_S^max = v_t · t_S^max, never shorter than the straight edge.
  return std::max((xi_RH.position - xi_0.position).norm(), config_.motion.v_t_m_s * out.t_S_max_s);
}

void Planner::plan_saliency_layer(PlanIteration& it, PlanResult& out) {
  const SaliencyLayerConfig& c = config_.saliency;
  const State4 xi_0 = it.root;
  const State4 xi_RH = out.path.back();
  const double straight_len = (xi_RH.position - xi_0.position).norm();
  const double d_S_max = saliency_length_budget(it, xi_0, xi_RH, out);  // eq. (10)
  // Alg. 1 l. 20–22: the straight edge σ_RH^E is the first candidate and the best so far.
  const double gain_RH = it.edge_saliency_gain(xi_0, xi_RH, c.gain_sample_period_s);
  out.straight_saliency_gain = gain_RH;
  out.saliency_gain = gain_RH;
  out.admissible_branches = 1;
  if (!it.gains.any_salient() || d_S_max <= straight_len + 1e-9) return;

  Tree& tree = out.saliency_tree;
  tree.reset(xi_0);
  // l. 18: S_ξRH, and V^S, the points a path within d_S^max can reach.
  detail::SaliencyTree saliency(it, tree, c, xi_RH, d_S_max, gain_RH);
  const double l_S = std::max(straight_len, c.min_edge_length_m);            // ℓ_S = ℓ'_E
  detail::grow_evaluate_select(it, tree, {}, saliency.spec(l_S), saliency);  // l. 23–35
  out.saliency_gain = saliency.best_score;
  out.admissible_branches = saliency.admissible_branches;
  if (saliency.best_branch.empty()) return;                      // the straight edge stays
  out.path = branch_to_goal(tree, saliency.best_branch, xi_RH);  // l. 36: σ^S
}

// --- beyond the paper: headings between the vertices ------------------------------------

void Planner::look_along_path(PlanIteration& it, PlanResult& out) const {
  if (!config_.gaze.enabled || it.out_of_time()) return;  // no schedule after the deadline
  const auto t0 = SteadyClock::now();
  GazeResult g = plan_gaze(out.path, config_.motion, config_.gaze, it.gains, it.deadline);
  if (g.deadline_hit) it.deadline_hit = true;  // the path keeps its own headings
  out.gaze_gain = g.gain;
  if (g.changed) out.path = std::move(g.path);
  out.timings.gaze_ms = ms_since(t0);
}

// --- after exploration: the saliency-driven phase ------------------------------------------

void Planner::plan_saliency_driven(PlanIteration& it, PlanResult& out) {
  const SaliencyDrivenConfig& c = config_.saliency_driven;
  out.path.clear();
  if (!it.gains.any_salient()) {
    out.status = PlanStatus::kMissionOver;
    out.message = "no salient voxel left";
    return;
  }
  Tree& tree = out.saliency_tree;
  tree.reset(it.root);
  detail::SaliencyDrivenTree driven(it, c, config_.saliency.gain_sample_period_s);
  // As in the first layer: the remainder of the previous best branch seeds the tree, so the
  // robot keeps heading for the views it chose unless the new tree finds better ones.
  std::vector<int32_t> seeded = it.seed(tree, saliency_branch_memory_, c.edge_length_m);
  detail::grow_evaluate_select(it, tree, std::move(seeded), driven.spec(), driven);
  out.saliency_gain = driven.best_score;
  if (driven.best < 0) {
    explore_instead(it, driven.seen_beyond_t_r, out);
    return;
  }
  out.path = extract_best_segment(tree, driven.best, it.root, saliency_branch_memory_);
  out.status = PlanStatus::kPathFound;
}

void Planner::explore_instead(PlanIteration& it, int seen_beyond_t_r, PlanResult& out) {
  // Salient voxels remain but no admissible node sees one: hovering would wait forever, so
  // explore what is left (the phase may have started at ε ≥ start_explored_fraction with
  // gain remaining); when nothing is left to explore either, the phase is complete.
  plan_exploration(it, out);
  if (out.has_path()) {
    out.message = "no salient voxel visible from any admissible node; exploring instead";
    return;
  }
  out.path.clear();
  if (out.saliency_tree.size() <= 1 || it.deadline_hit) {  // nothing decided: not the end
    out.status = it.deadline_hit ? PlanStatus::kDeadlineBestSoFar : PlanStatus::kNoAdmissiblePath;
    out.message = it.deadline_hit ? "the deadline stopped the saliency-driven tree"
                                  : "no collision-free motion from the current state";
    return;
  }
  out.status = PlanStatus::kMissionOver;
  // No node within the endurance left sees a salient voxel (best < 0 means every such node
  // scores 0), and nothing within it is left to explore.
  out.endurance_limited = seen_beyond_t_r > 0 || it.gain_out_of_reach;
  if (seen_beyond_t_r > 0)
    out.message = std::to_string(seen_beyond_t_r) +
                  " nodes see a salient voxel, all beyond the endurance left (" +
                  std::to_string(it.t_r) + " s)";
  else if (it.gain_out_of_reach)
    out.message =
        "no node sees a salient voxel, and the unexplored space left is beyond the "
        "endurance left";
  else
    out.message = "no remaining salient voxel is visible from any node of the tree";
}

}  // namespace vsep
