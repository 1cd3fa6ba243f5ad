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
// take up to δ / ψ̇_max longer). Positions are those of the path at the stage times: the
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
// evaluated); a schedule of more than 20000 views is not made. Deterministic: the gains are, and
// the dynamic programme is sequential.

#include <span>
#include <vector>

#include "vsep/engine/motion.hpp"
#include "vsep/engine/planner/gain_source.hpp"
#include "vsep/engine/planner/planner_config.hpp"  // GazeConfig

namespace vsep {

struct GazeResult {
  std::vector<State4> path;  // the input path when `changed` is false
  bool changed = false;
  double gain = 0.0;  // Σ_k G_S of the schedule (the stages' views, goal excluded)
  int views = 0;      // views whose gain was evaluated
};

/// The heading schedule along `path` (see the header comment). `path` needs two states.
[[nodiscard]] GazeResult plan_gaze(std::span<const State4> path, const MotionLimits& motion,
                                   const GazeConfig& config, const GainSource& gains);

}  // namespace vsep
