// The planner with the real gain kernels on a hand-built room: the second layer bends the
// path towards a salient poster off the direct line, within the time budget, and keeps the
// straight edge when nothing is salient.

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <vector>

#include "vsep/engine/kernel_gain_source.hpp"
#include "vsep/engine/planner/planner.hpp"

namespace vsep {
namespace {

// Path length vs the budget d_S^max: a sum of segment norms rounds.
constexpr double kLengthSlack_m = 1e-9;

constexpr double kR = 0.2;

void set(VoxelGrid& g, const VoxelKey& k, float lo) {
  g.set_log_odds(g.get_or_allocate(block_of(k)), local_index(k), lo);
}

// An 8 x 6 x 2.4 m room; walls, floor and ceiling occupied; the part x < 5 m known free,
// the rest unknown (where the exploration layer wants to go). Optionally a 1 x 0.8 m poster
// of salient voxels on the north wall at x in [2, 3].
VoxelGrid room(bool poster) {
  GridConfig c;
  c.resolution_m = kR;
  c.bounds = {Vec3d(0, 0, 0), Vec3d(8, 6, 2.4)};
  VoxelGrid g(c);
  for (int32_t z = -1; z <= 12; ++z)
    for (int32_t y = -1; y <= 30; ++y)
      for (int32_t x = -1; x <= 25; ++x) {
        const bool wall = z == -1 || z == 12 || y == -1 || y == 30 || x == -1;
        if (wall)
          set(g, {x, y, z}, 2.0f);
        else if (x < 25)
          set(g, {x, y, z}, -2.0f);
      }
  if (poster) {
    for (int32_t x = 10; x < 15; ++x)
      for (int32_t z = 4; z < 8; ++z) {
        const VoxelKey k{x, 30, z};
        g.set_saliency(g.get_or_allocate(block_of(k)), local_index(k), 230.f,
                       SaliencyState::kSalient, 0.f);
      }
  }
  return g;
}

PlannerConfig planner_config(uint64_t seed) {
  PlannerConfig c;
  c.seed = seed;
  c.saliency.budget.mode = TimeBudgetConfig::Mode::kFixedRatio;  // t_S^max = 2 t_E
  return c;
}

double distance_to_poster(const Vec3d& p) {
  const Vec3d lo(2.0, 6.0, 0.8), hi(3.0, 6.0, 1.6);
  return (p - p.cwiseMax(lo).cwiseMin(hi)).norm();
}

TEST(PlannerBehaviour, TheSecondLayerBendsTowardsThePosterWithinBudget) {
  const VoxelGrid with = room(true), without = room(false);
  const GainEvaluator eval([] {
    GainConfig c;
    c.camera = CameraModel::table_i();
    c.resolution_m = kR;
    return c;
  }());
  const KernelGainSource gains_with(eval, with), gains_without(eval, without);
  const State4 start{Vec3d(1.0, 3.0, 1.2), 0.0};
  int bent = 0;
  double closer = 0.0;
  constexpr int kSeeds = 8;
  for (uint64_t seed = 1; seed <= kSeeds; ++seed) {
    Planner a(planner_config(seed)), b(planner_config(seed));
    const PlanResult r = a.plan(with, gains_with, start, 0.0, no_deadline());
    const PlanResult s = b.plan(without, gains_without, start, 0.0, no_deadline());
    ASSERT_TRUE(r.has_path()) << to_string(r.status) << " " << r.message;
    ASSERT_TRUE(s.has_path());
    // Same first layer (same seed, same exploration gains: the poster is occupied-or-not
    // only through its label, and these voxels are unknown-free either way).
    EXPECT_EQ(r.path.back().position, s.path.back().position);
    // Without salient voxels: the straight edge.
    EXPECT_EQ(s.path.size(), 2u);
    EXPECT_EQ(s.saliency_tree.size(), 0u);
    // Within the length budget d_S^max = v_t · 2 t_E.
    double len = 0.0;
    for (std::size_t i = 1; i < r.path.size(); ++i)
      len += (r.path[i].position - r.path[i - 1].position).norm();
    EXPECT_LE(len, 0.125 * r.t_S_max_s + kLengthSlack_m);
    EXPECT_GE(r.saliency_gain, r.straight_saliency_gain);
    if (r.path.size() > 2) {
      ++bent;
      double d_path = 1e9;
      for (const State4& v : r.path)
        d_path = std::min(d_path, distance_to_poster(v.position));
      const double d_straight = std::min(distance_to_poster(r.path.front().position),
                                         distance_to_poster(r.path.back().position));
      closer += d_straight - d_path;
    }
    std::printf(
        "seed %llu: %zu waypoints, saliency gain %.1f (straight %.1f), length %.2f m of %.2f m "
        "budget\n",
        static_cast<unsigned long long>(seed), r.path.size(), r.saliency_gain,
        r.straight_saliency_gain, len, 0.125 * r.t_S_max_s);
  }
  EXPECT_GE(bent, kSeeds / 2) << "the second layer should usually find a detour";
  EXPECT_GT(closer, 0.0) << "detours should bring the robot closer to the poster";
}

// exploration.goal_yaw_candidates = k: ξ_RH keeps the position the tree chose and takes, of
// the k yaws evenly spaced from its sampled yaw, the one with the most unmapped volume in
// view (the first on a tie), for both planners; k = 1 is the sampled yaw.
TEST(PlannerBehaviour, TheGoalYawIsTheBestOfItsCandidatesByExplorationGain) {
  const VoxelGrid g = room(true);
  const GainEvaluator eval([] {
    GainConfig c;
    c.camera = CameraModel::table_i();
    c.resolution_m = kR;
    return c;
  }());
  const KernelGainSource gains(eval, g);
  const State4 start{Vec3d(1.0, 3.0, 1.2), 0.0};
  int turned = 0;
  for (const PlannerMode mode : {PlannerMode::kNbvp, PlannerMode::kVsep})
    for (uint64_t seed = 1; seed <= 4; ++seed) {
      PlannerConfig one = planner_config(seed), eight = one;
      one.mode = eight.mode = mode;
      eight.exploration.goal_yaw_candidates = 8;
      Planner a(one), b(eight);
      const PlanResult r = a.plan(g, gains, start, 0.0, no_deadline());
      const PlanResult s = b.plan(g, gains, start, 0.0, no_deadline());
      ASSERT_TRUE(r.has_path() && s.has_path());
      const State4 sampled = r.path.back(), chosen = s.path.back();  // ξ_RH
      EXPECT_EQ(chosen.position, sampled.position);                  // the same tree and branch
      std::vector<State4> views(8, sampled);
      for (int j = 1; j < 8; ++j)
        views[static_cast<std::size_t>(j)].yaw_rad =
            wrap_angle(sampled.yaw_rad + 2.0 * std::numbers::pi * j / 8);
      std::vector<double> gain(8);
      gains.exploration_gains(views, gain);
      std::size_t best = 0;
      for (std::size_t j = 1; j < 8; ++j)
        if (gain[j] > gain[best]) best = j;
      EXPECT_EQ(chosen.yaw_rad, views[best].yaw_rad) << seed;
      std::vector<double> at_chosen(1);
      gains.exploration_gains(std::span<const State4>(&chosen, 1), at_chosen);
      EXPECT_GE(at_chosen[0], gain[0]);  // never less than the sampled yaw sees
      turned += best != 0;
    }
  EXPECT_GE(turned, 4);  // the rule moved the yaw in most plans, not only kept it
  PlannerConfig bad = planner_config(1);
  bad.exploration.goal_yaw_candidates = 0;
  EXPECT_THROW(validate(bad), std::invalid_argument);
}

}  // namespace
}  // namespace vsep
