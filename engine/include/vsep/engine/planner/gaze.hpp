#pragma once
// Gaze along a path: a multirotor's yaw is free while it translates, so the headings along
// a chosen path can look at salient voxels between its vertices, not only at them.
//
// Given a path (path[0] the robot now, path.back() the goal ξ with its yaw) and the motion
// limits, the path is timed as the robot flies it (motion.hpp) and cut into stages of
// `period_s` (the last one shorter). At every stage boundary t_k the heading is one of B yaws
// ψ_0 + j δ on the circle (δ = 2π / B, the largest bin width with δ <= ψ̇_max period_s /
// steps_per_period), and consecutive headings differ by at most steps_per_period bins (so
// at most ψ̇_max per second; B is kept within [8, 360], so at very low or high yaw rates
// the step count per stage differs from steps_per_period). The schedule maximises
//
//   Σ_k G_S(p(t_k), ψ_k)         G_S: the inner sum of eq. (11) at one view
//
// by dynamic programming over (stage, bin), starting at the robot's yaw and arriving at the
// goal's yaw (within one bin of what the last stage's rate allows, so the last segment may
// take up to δ / ψ̇_max longer), subject to keeping the path's exploration:
//
//   Σ_k G_E(p(t_k), ψ_k) >= min_exploration_ratio · Σ_k G_E(p(t_k), ψ°(t_k))
//
// where G_E is the exploration gain of one view (gain_source.hpp, the same unmapped voxels
// counted at every stage, as the map is not updated within a plan) and ψ°(t) the heading the
// path flies without a schedule (interpolated between its vertices). When the most salient
// schedule breaks it, the schedule maximises Σ_k ((1 - t) G_S + t G_E) for the smallest t in
// [0, 1] that keeps it (bisection to 2^-24; Σ G_E of the optimum does not decrease with t); when
// no schedule on the bins keeps it, the path is unchanged. So the schedule keeps the floor;
// when the floor binds, no schedule on the bins is better in one sum and no worse in the other
// (when it does not, the most salient schedule is taken as the tie-breaking rule below picks
// it, not the one of most Σ G_E among equally salient ones); a schedule that no
// weight selects (inside the hull of the (Σ G_S, Σ G_E) pairs) is not found, and the path may
// stay unchanged while one exists. A ratio of 0 turns the floor off (no G_E is evaluated).
//
// Measured (4 seeds; arena at its scene defaults, e_low and e_medium on sim.yaml): without the
// floor the arena's explored share fell from 91 % to 86 % on average (seed 1: 97 % to 78 %);
// with it, 94 %; a per-stage floor instead (each view >= its reference) explored less.
// Evaluating G_E at every view up front (so that it also breaks ties in Σ G_S) gave the same
// views over the issue-22 protocol (per frame 1.31 against 1.29, geometric mean over six
// scenes) at 3-4x the planning time (arena: 20.2 / 60.6 ms mean / p95 against 5.3 / 21.1).
// Positions are those of the path at the stage times: the
// path's vertices are kept as waypoints, a waypoint is added at every stage boundary, and
// the yaw at a vertex is interpolated between its stage's two headings. So no new segment
// leaves the checked polyline, and each takes at most as long as the path took there (less
// where the path's time was set by a turn the schedule does not make, so later waypoints may
// be reached earlier than planned). Identical consecutive waypoints are merged.
// Ties go to the smaller turn, then the smaller bin. When no stage sees a salient voxel, or no
// schedule satisfies the limits, the path is returned unchanged.
//
// Cost: one batched saliency-gain call over at most (K - 1) B views (K stages; only the bins
// reachable from the start and from which the goal's yaw can still be reached are
// evaluated); G_E at the K - 1 reference views and at the most salient schedule's K - 1, and
// at all the views only when that schedule breaks the floor (none when no schedule sees a
// salient voxel); at most 26 dynamic programmes of O(K B (2 steps + 1)); a schedule of more
// than 20000 views is not made. Deterministic: the
// gains are, and the dynamic programme is sequential.

#include <chrono>
#include <span>
#include <vector>

#include "vsep/engine/motion.hpp"
#include "vsep/engine/planner/gain_source.hpp"
#include "vsep/engine/planner/planner_config.hpp"  // GazeConfig

namespace vsep {

struct GazeResult {
  std::vector<State4> path;  // the input path when `changed` is false
  bool changed = false;
  double gain = 0.0;              // Σ_k G_S of the schedule (the stages' views, goal excluded)
  double exploration_gain = 0.0;  // Σ_k G_E of the schedule, m³ (0: floor off)
  double reference_exploration_gain = 0.0;  // Σ_k G_E of the path's own headings, m³
  int views = 0;  // gain evaluations (G_S and G_E each count, the reference's included)
  /// The deadline passed before the schedule was decided: the path keeps its own headings.
  bool deadline_hit = false;
};

/// The heading schedule along `path` (see the header comment). `path` needs two states.
/// The gains are evaluated in chunks of kGazeChunk views with the deadline checked before
/// each: past it, the schedule is abandoned (deadline_hit, the path unchanged), so the
/// schedule overruns a deadline by at most one chunk's evaluation. Without a deadline the
/// result does not depend on the chunking (each view's gain is its own).
inline constexpr std::size_t kGazeChunk = 8;
[[nodiscard]] GazeResult plan_gaze(
    std::span<const State4> path, const MotionLimits& motion, const GazeConfig& config,
    const GainSource& gains,
    std::chrono::steady_clock::time_point deadline = std::chrono::steady_clock::time_point::max());

}  // namespace vsep
