#pragma once
// What one planning iteration shares between its layers (internal): the inputs, the
// collision checker, the iteration's random generator, the deadline, and the steps that
// grow a tree (extend, grow, seed) and choose a vertex's yaw.
//
// Threading: used from the planner's thread only (a batch's gains may be computed beside
// it, batch_pipeline.hpp). Lifetime: one plan() call; it keeps references to the grid, the
// gain source and the motion limits.

#include <cstdint>
#include <optional>
#include <vector>

#include "batch_pipeline.hpp"
#include "vsep/engine/motion.hpp"
#include "vsep/engine/planner/collision.hpp"
#include "vsep/engine/planner/planner.hpp"
#include "vsep/engine/planner/sampling.hpp"

namespace vsep::detail {

/// Extends the tree from the node nearest to `target` by at most `max_len` towards it.
/// Returns the new node's index, or nothing when the motion collides, or starts at the root
/// and is shorter than one voxel: the robot's own voxels are exempt from the collision check
/// (collision.hpp), and a first step that short would leave the robot inside them, so the
/// executed segment would not move it. Deeper in the tree short motions are allowed, as in
/// NBVP's RRT (docs/planner.md says why).
template <class YawFn, class AcceptFn>
std::optional<int32_t> extend(Tree& tree, const Vec3d& target, double max_len,
                              const CollisionChecker& checker, const MotionLimits& motion,
                              YawFn&& yaw_of, AcceptFn&& accept) {
  const int32_t parent = tree.nearest(target);
  const TreeNode& p = tree[static_cast<std::size_t>(parent)];
  Vec3d dir = target - p.state.position;
  const double len = dir.norm();
  if (len < (parent == 0 ? checker.resolution() : 1e-6)) return std::nullopt;
  if (len > max_len) dir *= max_len / len;
  const Vec3d pos = p.state.position + dir;
  const double step = dir.norm();
  if (!accept(p, pos, step)) return std::nullopt;
  if (!checker.segment_free(p.state.position, pos)) return std::nullopt;
  TreeNode n;
  n.state = {pos, yaw_of(p, pos, step)};
  n.parent = parent;
  n.length_m = p.length_m + step;
  n.time_s = p.time_s + travel_time_s(p.state, n.state, motion);
  return tree.add(n);
}

/// How a tree grows: batch size, node and attempt caps, edge length.
struct GrowthLimits {
  int batch = 1;
  int max_nodes = 0;     // besides the root
  int max_attempts = 0;  // samples drawn, kept or not
  double edge_length_m = 0.0;
};

struct PlanIteration {
  /// `root` is ξ_0 (Alg. 1 l. 1) with its yaw wrapped; `t_r` the remaining endurance (s).
  PlanIteration(const VoxelGrid& grid, const GainSource& gains, const State4& root, double t_r,
                Deadline deadline, const PlannerConfig& config, uint64_t seed);

  const VoxelGrid& grid;
  const GainSource& gains;
  const MotionLimits& motion;
  const State4 root;
  const double t_r;  // remaining endurance (s)
  const Deadline deadline;
  const CollisionChecker checker;
  Rng rng;
  const Aabb sample_box;  // V^E shrunk by half the collision box
  bool deadline_hit = false;
  /// Set by plan_exploration(): gain remains, but no branch that sees it fits t_r.
  bool gain_out_of_reach = false;
  GainBatch batch;  // the gains of the batch being evaluated

  /// A target for T^E and T^SD. NBVP samples in the ball around the root whose radius is
  /// the diagonal of V^E and drops what falls outside V^E. That ball holds all of V^E, so its
  /// samples that are kept are uniform in V^E: sample there directly (in long, flat volumes
  /// such as the arena, 98 % of the ball's samples fall outside and used up the attempt
  /// budget with a dozen nodes).
  [[nodiscard]] Vec3d sample_V_E() { return sample_in_box(sample_box, rng); }
  /// The acceptance test of trees without one (all but T^S).
  static bool any_motion(const TreeNode&, const Vec3d&, double) { return true; }

  /// Whether the deadline has passed (remembered in deadline_hit once it has).
  [[nodiscard]] bool out_of_time() {
    if (!deadline_hit && SteadyClock::now() >= deadline) deadline_hit = true;
    return deadline_hit;
  }

  /// Incrementally builds `tree` (Alg. 1 l. 7, l. 24): samples (`sample()` → a target;
  /// targets outside sample_box are dropped) and extends it until `pending` holds
  /// `lim.batch` new nodes, the tree has `lim.max_nodes` nodes besides the root, or
  /// `attempts` reaches `lim.max_attempts`.
  template <class SampleFn, class YawFn, class AcceptFn>
  void grow(Tree& tree, std::vector<int32_t>& pending, const GrowthLimits& lim, int& attempts,
            SampleFn&& sample, YawFn&& yaw_of, AcceptFn&& accept) {
    while (static_cast<int>(pending.size()) < lim.batch &&
           static_cast<int>(tree.size()) - 1 < lim.max_nodes && attempts < lim.max_attempts) {
      ++attempts;
      const Vec3d p = sample();
      if (!sample_box.contains(p)) continue;
      if (const auto n = extend(tree, p, lim.edge_length_m, checker, motion, yaw_of, accept))
        pending.push_back(*n);
    }
  }

  /// Seeds `tree` from memory (NBVP's re-use of the last best branch): extends it towards
  /// the states of `memory`, in order and with their yaws; returns the new nodes and
  /// forgets the branch.
  [[nodiscard]] std::vector<int32_t> seed(Tree& tree, std::vector<State4>& memory,
                                          double edge_length_m);

  /// Eq. (11) of the single edge a → b (edge_views()).
  [[nodiscard]] double edge_saliency_gain(const State4& a, const State4& b, double sample_period_s);

  /// The yaw of a new vertex at `pos` reached from `parent`, as an offset from `center` in
  /// [-half, half): of k offsets stratified over that interval with one random phase, the
  /// one whose edge from `parent` has the largest eq. (11) (edge_views()). With k = 1 it is
  /// one uniform offset and no gain is evaluated; when no candidate sees a salient voxel, a
  /// random one of them. Of the longest run of adjacent best candidates (`circular`: the
  /// run may wrap around) the middle one (iteration.cpp says why).
  [[nodiscard]] double best_yaw_offset(const State4& parent, const Vec3d& pos, double center,
                                       double half, int k, bool circular, double sample_period_s);

 private:
  std::vector<State4> views_;  // scratch of edge_saliency_gain() and best_yaw_offset()
  std::vector<double> values_;
  std::vector<int> counts_;
  std::vector<double> cand_gains_;
};

}  // namespace vsep::detail
