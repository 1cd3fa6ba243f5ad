#pragma once
// The VSEP planner (paper §IV-B, Algorithm 1) and its NBVP mode.
//
// One call of plan() is one receding-horizon iteration:
//   1. exploration layer: an RRT T^E rooted at ξ_0 in known free space, exploration gain of
//      each node (batched, parallel in the gain source), the best branch, its first edge
//      σ_RH^E ending at ξ_RH (NBVP). No positive gain: exploration is done.
//   2. time budget t_S^max, eq. (10).
//   3. saliency layer (VSEP only): an RRT T^S inside the prolate spheroid V^S with foci ξ_0,
//      ξ_RH and major axis v_t · t_S^max; branches that reach the local set around ξ_RH and,
//      with the exact connection to ξ_RH, fit the length budget are admissible; the best by
//      saliency gain (eq. 11), the straight edge included, is the path.
//   4. after exploration (VSEP): the saliency-driven phase, a single tree T^SD in V^E scored
//      by saliency gain; its best branch's first edge, until no salient voxel remains.
// Branch scores: branch_gain.hpp. Frames and units: states in the world frame W (m, rad),
// times in seconds of mission time. How the code maps onto Algorithm 1: docs/planner.md.
//
// Anytime: the trees stop growing at the deadline and the best admissible result so far is
// returned. plan() never throws; every outcome is a PlanStatus.
// Determinism: for a given seed and sequence of inputs the output is identical, whatever the
// thread count (the trees are grown serially from a per-iteration generator; gain
// evaluation is parallel inside the GainSource, and T^S's gains of one batch are computed
// in a TBB task beside the growth of its next batch, which needs no gain).
// Threading: a Planner is used from one thread at a time; it holds no global state.
// Lifetime: plan() keeps no reference to its arguments after it returns; a PlanResult owns
// its path and trees.

#include <chrono>
#include <string>
#include <vector>

#include "vsep/engine/planner/gain_source.hpp"
#include "vsep/engine/planner/planner_config.hpp"
#include "vsep/engine/planner/tree.hpp"
#include "vsep/kernels/voxel_grid.hpp"

namespace vsep {

namespace detail {
struct PlanIteration;  // engine/src/planner/iteration.hpp
}

using SteadyClock = std::chrono::steady_clock;
using Deadline = SteadyClock::time_point;
[[nodiscard]] inline Deadline no_deadline() {
  return Deadline::max();
}

enum class PlanStatus : uint8_t {
  kPathFound = 0,      // a path for this iteration
  kDeadlineBestSoFar,  // the deadline stopped the trees or the heading schedule (the path
                       // then keeps its own headings); path is the best found so far
  kNoAdmissiblePath,   // no collision-free node fits the remaining endurance
  kExplorationDone,    // no positive exploration gain (NBVP mode: the mission is complete)
  kMissionOver,        // endurance spent or (NBVP) the space left to explore beyond it, or
                       // (VSEP) no salient voxel left after exploration
                       // (PlanResult::endurance_limited says which)
  kInvalidInput,       // non-finite state or a state outside the bounds
  kInternalError,      // an exception inside the planner (message says which)
};
[[nodiscard]] const char* to_string(PlanStatus s);

enum class PlanPhase : uint8_t { kExploration = 0, kSaliencyDriven };
[[nodiscard]] const char* to_string(PlanPhase p);

struct PlanTimings {
  double exploration_ms = 0.0;
  double saliency_ms = 0.0;
  double gaze_ms = 0.0;  // the heading schedule along the path (GazeConfig)
  double total_ms = 0.0;
};

struct PlanResult {
  PlanStatus status = PlanStatus::kNoAdmissiblePath;
  PlanPhase phase = PlanPhase::kExploration;
  /// Waypoints from the current state (first) to the goal (last); empty without a path.
  std::vector<State4> path;
  double exploration_gain = 0.0;        // best branch gain of T^E (m³)
  double saliency_gain = 0.0;           // eq. (11) of the chosen path
  double straight_saliency_gain = 0.0;  // eq. (11) of σ_RH^E
  double gaze_gain = 0.0;  // Σ eq. (11) of the heading schedule's stages (0: no schedule)
  double t_E_s = 0.0;      // travel time of the straight edge ξ_0 → ξ_RH
  double t_S_max_s = 0.0;  // eq. (10)
  double zeta = 0.0;
  int admissible_branches = 0;  // of T^S, the straight edge included
  PlanTimings timings;
  std::string message;
  /// With kMissionOver: true when the endurance ended it (spent, or the nodes that would see
  /// a salient voxel, or the unexplored space left, all lie beyond the time left); false when
  /// nothing is left to do within reach: no salient voxel left, or none visible from any node
  /// of the saliency-driven tree, and no exploration gain anywhere. (Boxed in, or stopped by
  /// the deadline, is kNoAdmissiblePath or kDeadlineBestSoFar, not kMissionOver.)
  bool endurance_limited = false;
  /// The trees of this iteration, for inspection and drawing.
  Tree exploration_tree;
  Tree saliency_tree;
  int32_t best_exploration_node = -1;

  [[nodiscard]] bool has_path() const { return path.size() >= 2; }
};

class Planner {
 public:
  explicit Planner(const PlannerConfig& config);  // validates; throws std::invalid_argument

  /// One iteration. `mission_time_s` is the time since the mission started (for the
  /// remaining endurance t_r and the exploration rate).
  [[nodiscard]] PlanResult plan(const VoxelGrid& grid, const GainSource& gains, const State4& state,
                                double mission_time_s, Deadline deadline) noexcept;

  [[nodiscard]] PlanPhase phase() const { return phase_; }
  [[nodiscard]] const PlannerConfig& config() const { return config_; }
  [[nodiscard]] uint64_t iterations() const { return iteration_; }
  /// Forget the branch memory, the exploration-rate history and the phase.
  void reset();

 private:
  using Iteration = detail::PlanIteration;
  void plan_exploration_phase(Iteration& it, PlanResult& out);
  void plan_exploration(Iteration& it, PlanResult& out);
  [[nodiscard]] double saliency_length_budget(const Iteration& it, const State4& xi_0,
                                              const State4& xi_RH, PlanResult& out) const;
  void plan_saliency_layer(Iteration& it, PlanResult& out);
  void plan_saliency_driven(Iteration& it, PlanResult& out);
  void explore_instead(Iteration& it, int seen_beyond_t_r, PlanResult& out);
  void look_along_path(Iteration& it, PlanResult& out) const;

  PlannerConfig config_;
  TimeBudget budget_;
  std::vector<State4> branch_memory_;           // remainder of the last best exploration branch
  std::vector<State4> saliency_branch_memory_;  // the same for the saliency-driven tree
  uint64_t iteration_ = 0;
  PlanPhase phase_ = PlanPhase::kExploration;
};

}  // namespace vsep
