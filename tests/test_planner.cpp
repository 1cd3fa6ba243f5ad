// Planner logic on hand-built maps with analytic gain sources. The behaviour with the real
// gain kernels is tested in test_planner_behaviour.cpp.

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <string>

#include "vsep/engine/motion.hpp"
#include "vsep/engine/planner/planner.hpp"

namespace vsep {
namespace {

// Path lengths vs their bounds: sums of segment norms round.
constexpr double kLengthSlack_m = 1e-9;
// Yaw turns vs their rate / candidate bounds: wrap_angle and products round.
constexpr double kTurnSlack_rad = 1e-9;
// Planner saliency gain vs the same sum recomputed by hand, relative (summation order differs).
constexpr double kGainRelTolerance = 1e-9;
// One uniform yaw is aligned with the bearing about 1/8 of the time; 0.3 bounds that loosely.
constexpr double kMaxUniformAlignedFraction = 0.3;
// Mean signed yaw offset from the target bearing over > 300 vertices: no bias beyond 0.1 rad.
constexpr double kMaxMeanYawOffset_rad = 0.1;
// Mean resultant length of uniform yaws over > 50 vertices is ~1/sqrt(n); 0.3 flags a bias.
constexpr double kMaxMeanResultantLength = 0.3;
// A deadline already past: at most one batch of work, with room for a loaded CI machine.
constexpr double kMaxPromptReturn_ms = 50.0;

// Exploration gain: unknown voxels inside V^E within 2 m of the view (no visibility), × r³.
// Saliency gain: Σ S_m e^(−0.2 z²) over salient voxels within 4.5 m (no visibility).
class AnalyticGains : public GainSource {
 public:
  explicit AnalyticGains(const VoxelGrid& g) : g_(g) {}
  void exploration_gains(std::span<const State4> views, std::span<double> out) const override {
    const double r = g_.resolution();
    for (std::size_t i = 0; i < views.size(); ++i) {
      const VoxelKey c = g_.key_of(views[i].position);
      int n = 0;
      for (int32_t z = c.z - 10; z <= c.z + 10; ++z)
        for (int32_t y = c.y - 10; y <= c.y + 10; ++y)
          for (int32_t x = c.x - 10; x <= c.x + 10; ++x) {
            const VoxelKey k{x, y, z};
            if (!g_.in_bounds(k) || (g_.center_of(k) - views[i].position).norm() > 2.0) continue;
            n += g_.state(k) == VoxelState::kUnknown ? 1 : 0;
          }
      out[i] = n * r * r * r;
    }
  }
  void saliency_gains(std::span<const State4> views, std::span<double> out) const override {
    for (std::size_t i = 0; i < views.size(); ++i) {
      double s = 0.0;
      for (const VoxelKey& k : g_.salient_voxels()) {
        const double z = (g_.center_of(k) - views[i].position).norm();
        if (z <= 4.5) s += 200.0 * std::exp(-0.2 * z * z);
      }
      out[i] = s;
    }
  }
  bool any_salient() const override { return !g_.salient_voxels().empty(); }

 private:
  const VoxelGrid& g_;
};

GridConfig room() {
  GridConfig c;
  c.resolution_m = 0.2;
  c.bounds = {Vec3d(0, 0, 0), Vec3d(8, 6, 2)};
  return c;
}

void set(VoxelGrid& g, const VoxelKey& k, float lo) {
  g.set_log_odds(g.get_or_allocate(block_of(k)), local_index(k), lo);
}

/// Free up to x < x_known, unknown beyond: the robot has explored the left part.
VoxelGrid half_known(double x_known) {
  VoxelGrid g(room());
  for (int32_t z = 0; z < 10; ++z)
    for (int32_t y = 0; y < 30; ++y)
      for (int32_t x = 0; x < 40; ++x)
        if ((x + 0.5) * 0.2 < x_known) set(g, {x, y, z}, -2.0f);
  return g;
}

PlannerConfig config(PlannerMode mode, uint64_t seed) {
  PlannerConfig c;
  c.mode = mode;
  c.seed = seed;
  return c;
}

void expect_same_path(const std::vector<State4>& a, const std::vector<State4>& b) {
  ASSERT_EQ(a.size(), b.size());
  for (std::size_t i = 0; i < a.size(); ++i) {
    EXPECT_EQ(a[i].position, b[i].position) << "waypoint " << i;
    EXPECT_EQ(a[i].yaw_rad, b[i].yaw_rad) << "waypoint " << i;
  }
}

double path_length(const std::vector<State4>& p) {
  double l = 0.0;
  for (std::size_t i = 1; i < p.size(); ++i)
    l += (p[i].position - p[i - 1].position).norm();
  return l;
}

TEST(Planner, ExplorationStepIsOneCollisionFreeEdgeTowardsTheUnknown) {
  const VoxelGrid g = half_known(4.0);
  const AnalyticGains gains(g);
  Planner p(config(PlannerMode::kNbvp, 3));
  const State4 s{Vec3d(1.0, 3.0, 1.0), 0.0};
  const PlanResult r = p.plan(g, gains, s, 0.0, no_deadline());
  ASSERT_EQ(r.status, PlanStatus::kPathFound) << r.message;
  ASSERT_EQ(r.path.size(), 2u);
  EXPECT_EQ(r.path[0].position, s.position);
  EXPECT_LE(path_length(r.path), p.config().exploration.edge_length_m + kLengthSlack_m);
  EXPECT_GT(r.exploration_gain, 0.0);
  EXPECT_TRUE(
      CollisionChecker(g, {}, s.position).segment_free(r.path[0].position, r.path[1].position));
  // The unknown is at x > 4: the best branch heads there.
  EXPECT_GT(r.path[1].position.x(), s.position.x());
  EXPECT_GE(r.exploration_tree.size(), static_cast<std::size_t>(p.config().exploration.n_min) + 1);
}

TEST(Planner, SameSeedSameResultDifferentSeedDifferentTree) {
  const VoxelGrid g = half_known(4.0);
  const AnalyticGains gains(g);
  Planner a(config(PlannerMode::kVsep, 9)), b(config(PlannerMode::kVsep, 9)),
      c(config(PlannerMode::kVsep, 10));
  const State4 s{Vec3d(1.0, 3.0, 1.0), 0.3};
  const PlanResult ra = a.plan(g, gains, s, 0.0, no_deadline());
  const PlanResult rb = b.plan(g, gains, s, 0.0, no_deadline());
  const PlanResult rc = c.plan(g, gains, s, 0.0, no_deadline());
  expect_same_path(ra.path, rb.path);
  EXPECT_NE(ra.exploration_tree[1].state.position, rc.exploration_tree[1].state.position);
}

/// half_known(5) with salient voxels on a "poster" at y = 5.8, x in [1, 2], z in [0.8, 1.4],
/// off the straight line.
VoxelGrid with_poster() {
  VoxelGrid g = half_known(5.0);
  for (int32_t x = 5; x < 10; ++x)
    for (int32_t z = 4; z < 7; ++z) {
      const VoxelKey k{x, 29, z};
      set(g, k, 2.0f);
      g.set_saliency(g.get_or_allocate(block_of(k)), local_index(k), 220.f, SaliencyState::kSalient,
                     0.f);
    }
  return g;
}

TEST(Planner, SecondLayerBranchesAreAdmissible) {
  const VoxelGrid g = with_poster();
  const AnalyticGains gains(g);
  int bent = 0;
  for (uint64_t seed = 1; seed <= 12; ++seed) {
    PlannerConfig cfg = config(PlannerMode::kVsep, seed);
    Planner p(cfg);
    const State4 s{Vec3d(1.0, 2.0, 1.0), 0.0};
    const PlanResult r = p.plan(g, gains, s, 0.0, no_deadline());
    ASSERT_TRUE(r.has_path()) << to_string(r.status) << " " << r.message;
    const double d_S_max = cfg.motion.v_t_m_s * r.t_S_max_s;
    const State4 xi_RH = r.path.back();
    EXPECT_EQ(r.path.front().position, s.position);
    // Length budget (eq. 10 → d_S^max), never shorter than the straight edge.
    EXPECT_LE(path_length(r.path),
              std::max(d_S_max, (xi_RH.position - s.position).norm()) + kLengthSlack_m);
    // Every edge collision-free; the exact connection ends on ξ_RH from inside the local set.
    const CollisionChecker cc(g, cfg.collision, s.position);
    for (std::size_t i = 1; i < r.path.size(); ++i)
      EXPECT_TRUE(cc.segment_free(r.path[i - 1].position, r.path[i].position));
    if (r.path.size() > 2) {
      ++bent;
      EXPECT_LE((r.path[r.path.size() - 2].position - xi_RH.position).norm(),
                cfg.saliency.local_set_radius_m + 1e-9);
      EXPECT_GE(r.saliency_gain, r.straight_saliency_gain);
    }
    // Yaw changes within ψ̇_max × edge time on the tree's edges.
    for (std::size_t i = 1; i + 1 < r.path.size(); ++i) {
      const double len = (r.path[i].position - r.path[i - 1].position).norm();
      const double turn = std::abs(wrap_angle(r.path[i].yaw_rad - r.path[i - 1].yaw_rad));
      EXPECT_LE(turn, cfg.motion.yaw_rate_max_rad_s * len / cfg.motion.v_t_m_s + kTurnSlack_rad);
    }
  }
  EXPECT_GT(bent, 0) << "no seed produced a saliency-aware detour";
}

TEST(Planner, GainSamplingCoarserThanEveryEdgeIsTheVertexGain) {
  const VoxelGrid g = with_poster();
  const AnalyticGains gains(g);
  for (uint64_t seed = 1; seed <= 6; ++seed) {
    PlannerConfig a = config(PlannerMode::kVsep, seed), b = a;
    b.saliency.gain_sample_period_s = 1e6;  // one view per edge: its end
    const State4 s{Vec3d(1.0, 2.0, 1.0), 0.0};
    Planner pa(a), pb(b);
    const PlanResult ra = pa.plan(g, gains, s, 0.0, no_deadline());
    const PlanResult rb = pb.plan(g, gains, s, 0.0, no_deadline());
    SCOPED_TRACE("seed " + std::to_string(seed));
    expect_same_path(ra.path, rb.path);
    EXPECT_EQ(ra.saliency_gain, rb.saliency_gain);
    EXPECT_EQ(ra.straight_saliency_gain, rb.straight_saliency_gain);
  }
}

TEST(Planner, SampledGainScoresTheStatesAlongThePath) {
  // With gain_sample_period_s = T, a path scores Σ over its edges of the gains at the states
  // the robot passes every T seconds of travel (each edge's end included).
  const VoxelGrid g = with_poster();
  const AnalyticGains gains(g);
  constexpr double kPeriod = 2.0;
  int bent = 0;
  // Also with the yaw of every vertex chosen from 8 candidates by the same sampled gain.
  for (uint64_t run = 0; run < 12; ++run) {
    const uint64_t seed = 1 + run % 6;
    PlannerConfig c = config(PlannerMode::kVsep, seed);
    c.saliency.gain_sample_period_s = kPeriod;
    c.saliency.yaw_candidates = run < 6 ? 1 : 8;
    Planner p(c);
    const PlanResult r = p.plan(g, gains, {Vec3d(1.0, 2.0, 1.0), 0.0}, 0.0, no_deadline());
    ASSERT_TRUE(r.has_path());
    bent += r.path.size() > 2 ? 1 : 0;
    double expected = 0.0;
    std::vector<State4> views;
    for (std::size_t i = 1; i < r.path.size(); ++i) {
      const State4 &a = r.path[i - 1], &b = r.path[i];
      const int k =
          std::max(1, static_cast<int>(std::ceil(travel_time_s(a, b, c.motion) / kPeriod - 1e-9)));
      views.clear();
      for (int j = 1; j <= k; ++j)
        views.push_back(j == k ? b : interpolate(a, b, static_cast<double>(j) / k));
      std::vector<double> v(views.size());
      gains.saliency_gains(views, v);
      for (const double x : v)
        expected += x;
    }
    EXPECT_NEAR(r.saliency_gain, expected, kGainRelTolerance * std::max(1.0, expected))
        << "seed " << seed;
    EXPECT_GE(r.saliency_gain, r.straight_saliency_gain);
  }
  EXPECT_GT(bent, 0);
  PlannerConfig bad = config(PlannerMode::kVsep, 1);
  bad.saliency.gain_sample_period_s = -1.0;
  EXPECT_THROW(Planner{bad}, std::invalid_argument);
  // Found by fuzzing: a denormal period asked for more views per edge than an int holds.
  bad.saliency.gain_sample_period_s = 1e-300;
  EXPECT_THROW(Planner{bad}, std::invalid_argument);
}

/// Saliency gain that depends on the heading: Σ over salient voxels of max(0, cos(ψ − β)),
/// β the horizontal bearing from the view to the voxel. With one salient voxel the best of a
/// set of yaws is the one nearest to β.
class HeadingGains : public AnalyticGains {
 public:
  explicit HeadingGains(const VoxelGrid& g) : AnalyticGains(g), g_(g) {}
  void saliency_gains(std::span<const State4> views, std::span<double> out) const override {
    for (std::size_t i = 0; i < views.size(); ++i) {
      double s = 0.0;
      for (const VoxelKey& k : g_.salient_voxels())
        s += std::max(0.0, std::cos(views[i].yaw_rad - bearing(views[i].position, k)));
      out[i] = s;
    }
  }
  [[nodiscard]] double bearing(const Vec3d& from, const VoxelKey& k) const {
    const Vec3d d = g_.center_of(k) - from;
    return std::atan2(d.y(), d.x());
  }

 private:
  const VoxelGrid& g_;
};

void make_salient(VoxelGrid& g, const VoxelKey& k) {
  set(g, k, 2.0f);
  g.set_saliency(g.get_or_allocate(block_of(k)), local_index(k), 220.f, SaliencyState::kSalient,
                 0.f);
}

/// The largest yaw change ψ̇_max allows on the edge into vertex `n` of the T^S tree `t`.
double allowed_turn(const PlannerConfig& c, const Tree& t, const TreeNode& n) {
  const double step = n.length_m - t[static_cast<std::size_t>(n.parent)].length_m;
  return std::min(std::numbers::pi, c.motion.yaw_rate_max_rad_s * step / c.motion.v_t_m_s);
}

/// One vertex of a T^S tree: its yaw change from the parent, the change ψ̇_max allows, and
/// the change that would face `target`.
struct VertexTurn {
  uint64_t seed;
  std::size_t vertex;
  double turn, max_turn, want;
};

/// The T^S vertices of the first VSEP plans (seeds 1-6, 8 yaw candidates) from (1, 2, 1) m.
std::vector<VertexTurn> second_layer_turns(const VoxelGrid& g, const HeadingGains& gains,
                                           const VoxelKey& target) {
  std::vector<VertexTurn> out;
  for (uint64_t seed = 1; seed <= 6; ++seed) {
    PlannerConfig c = config(PlannerMode::kVsep, seed);
    c.saliency.yaw_candidates = 8;
    Planner p(c);
    const PlanResult r = p.plan(g, gains, {Vec3d(1.0, 2.0, 1.0), 0.0}, 0.0, no_deadline());
    EXPECT_TRUE(r.has_path()) << r.message;
    const Tree& t = r.saliency_tree;
    for (std::size_t i = 1; i < t.size(); ++i) {
      const TreeNode& n = t[i];
      const double parent_yaw = t[static_cast<std::size_t>(n.parent)].state.yaw_rad;
      out.push_back({seed, i, wrap_angle(n.state.yaw_rad - parent_yaw), allowed_turn(c, t, n),
                     wrap_angle(gains.bearing(n.state.position, target) - parent_yaw)});
    }
  }
  return out;
}

TEST(Planner, YawCandidatesTurnSaliencyDrivenVerticesTowardsTheSalientVoxel) {
  VoxelGrid g = half_known(100.0);  // everything known: the saliency-driven phase at once
  const VoxelKey target{20, 15, 5};
  make_salient(g, target);
  const HeadingGains gains(g);
  const State4 s{Vec3d(1.0, 1.0, 1.0), 0.0};
  // The fraction of the tree's vertices whose yaw is within π/k of the bearing to the voxel.
  auto aligned = [&](int k, uint64_t seed) {
    PlannerConfig c = config(PlannerMode::kVsep, seed);
    c.saliency_driven.yaw_candidates = k;
    Planner p(c);
    const PlanResult r = p.plan(g, gains, s, 0.0, no_deadline());
    EXPECT_EQ(r.phase, PlanPhase::kSaliencyDriven);
    EXPECT_EQ(r.status, PlanStatus::kPathFound) << r.message;
    const Tree& t = r.saliency_tree;
    EXPECT_GT(t.size(), 50u);
    int n = 0;
    for (std::size_t i = 1; i < t.size(); ++i) {
      const double off =
          wrap_angle(t[i].state.yaw_rad - gains.bearing(t[i].state.position, target));
      n += std::abs(off) <= std::numbers::pi / 8 + 1e-9 ? 1 : 0;
    }
    return static_cast<double>(n) / static_cast<double>(t.size() - 1);
  };
  for (uint64_t seed = 1; seed <= 3; ++seed) {
    SCOPED_TRACE("seed " + std::to_string(seed));
    // 8 yaws stratified over the circle: the best is the one nearest to the bearing.
    EXPECT_EQ(aligned(8, seed), 1.0);
    // One uniform yaw: about 1/8 of them.
    EXPECT_LT(aligned(1, seed), kMaxUniformAlignedFraction);
  }
  PlannerConfig bad = config(PlannerMode::kVsep, 1);
  bad.saliency_driven.yaw_candidates = 0;
  EXPECT_THROW(Planner{bad}, std::invalid_argument);
}

TEST(Planner, YawCandidatesTurnSecondLayerVerticesTowardsTheSalientVoxelWithinTheYawRate) {
  VoxelGrid g = half_known(5.0);
  const VoxelKey target{7, 29, 5};  // (1.5, 5.9, 1.1) m, on the far wall of the known part
  make_salient(g, target);
  const HeadingGains gains(g);
  constexpr int kCandidates = 8;
  int checked = 0;
  for (const VertexTurn& v : second_layer_turns(g, gains, target)) {
    EXPECT_LE(std::abs(v.turn), v.max_turn + kTurnSlack_rad)
        << "vertex " << v.vertex;  // the yaw rate
    // Where the bearing is within the allowed turn, the chosen yaw is the candidate nearest
    // to it: within one stratum (2 max_turn / k) of it, the candidates being spaced so.
    if (std::abs(v.want) > v.max_turn) continue;
    ++checked;
    EXPECT_LE(std::abs(wrap_angle(v.turn - v.want)),
              2.0 * v.max_turn / kCandidates + kTurnSlack_rad)
        << "seed " << v.seed << " vertex " << v.vertex;
  }
  EXPECT_GT(checked, 100);
}

/// As the real eq. (11): the yaw matters only through which voxels are in view. Here a voxel
/// counts 1 when its bearing is within ±45° of the yaw, so neighbouring yaws tie.
class InViewGains : public HeadingGains {
 public:
  using HeadingGains::HeadingGains;
  void saliency_gains(std::span<const State4> views, std::span<double> out) const override {
    HeadingGains::saliency_gains(views, out);  // Σ max(0, cos(ψ − β))
    for (double& x : out)
      x = x >= std::cos(std::numbers::pi / 4) ? 1.0 : 0.0;  // one voxel: in view or not
  }
};

TEST(Planner, TiedYawCandidatesPutTheSalientVoxelInTheMiddleOfTheView) {
  // Saliency-driven tree, 8 yaws 45° apart: two of them have the voxel in view. Taking the
  // first of them would leave it 22.5° off centre on average, always on the same side.
  VoxelGrid g = half_known(100.0);
  const VoxelKey target{20, 15, 5};
  make_salient(g, target);
  const InViewGains gains(g);
  double sum = 0.0;
  int n = 0;
  for (uint64_t seed = 1; seed <= 3; ++seed) {
    PlannerConfig c = config(PlannerMode::kVsep, seed);
    c.saliency_driven.yaw_candidates = 8;
    Planner p(c);
    const PlanResult r = p.plan(g, gains, {Vec3d(1.0, 1.0, 1.0), 0.0}, 0.0, no_deadline());
    ASSERT_EQ(r.status, PlanStatus::kPathFound) << r.message;
    for (std::size_t i = 1; i < r.saliency_tree.size(); ++i) {
      const State4& v = r.saliency_tree[i].state;
      const double off = wrap_angle(v.yaw_rad - gains.bearing(v.position, target));
      EXPECT_LT(std::abs(off), std::numbers::pi / 4) << "seed " << seed << " vertex " << i;
      sum += off;
      ++n;
    }
  }
  ASSERT_GT(n, 300);
  EXPECT_LT(std::abs(sum / n), kMaxMeanYawOffset_rad)
      << "mean offset " << sum / n << " rad over " << n;

  // Second layer: where every allowed turn keeps the voxel in view, all candidates tie and
  // the middle one, no turn, is taken (the first would be the largest clockwise turn).
  VoxelGrid h = half_known(5.0);
  const VoxelKey poster{7, 29, 5};
  make_salient(h, poster);
  const InViewGains hg(h);
  double turn_sum = 0.0, turn_max_sum = 0.0;
  int m = 0;
  for (const VertexTurn& v : second_layer_turns(h, hg, poster)) {
    if (std::abs(v.want) + v.max_turn >= std::numbers::pi / 4 - 1e-6) continue;  // not all tie
    turn_sum += std::abs(v.turn);
    turn_max_sum += v.max_turn;
    ++m;
  }
  ASSERT_GT(m, 20);
  // The middle of 8 stratified offsets over [-max_turn, max_turn): within max_turn / 4.
  EXPECT_LE(turn_sum, 0.25 * turn_max_sum + kTurnSlack_rad) << m << " vertices";
}

TEST(Planner, WithoutSalientVoxelsTheSecondLayerKeepsTheStraightEdge) {
  const VoxelGrid g = half_known(4.0);
  const AnalyticGains gains(g);
  Planner p(config(PlannerMode::kVsep, 5));
  const PlanResult r = p.plan(g, gains, {Vec3d(1.0, 3.0, 1.0), 0.0}, 0.0, no_deadline());
  ASSERT_EQ(r.status, PlanStatus::kPathFound);
  EXPECT_EQ(r.path.size(), 2u);
  EXPECT_EQ(r.saliency_tree.size(), 0u);
}

TEST(Planner, ExplorationDoneEndsNbvpAndStartsTheSaliencyDrivenPhase) {
  VoxelGrid g = half_known(100.0);  // everything known
  const AnalyticGains gains(g);
  Planner nbvp(config(PlannerMode::kNbvp, 1));
  const State4 s{Vec3d(2.0, 3.0, 1.0), 0.0};
  EXPECT_EQ(nbvp.plan(g, gains, s, 10.0, no_deadline()).status, PlanStatus::kExplorationDone);

  Planner vsep(config(PlannerMode::kVsep, 1));
  const PlanResult none = vsep.plan(g, gains, s, 10.0, no_deadline());
  EXPECT_EQ(vsep.phase(), PlanPhase::kSaliencyDriven);
  EXPECT_EQ(none.status, PlanStatus::kMissionOver);  // no salient voxel at all

  const VoxelKey k{30, 29, 5};
  set(g, k, 2.0f);
  g.set_saliency(g.get_or_allocate(block_of(k)), local_index(k), 220.f, SaliencyState::kSalient,
                 0.f);
  const PlanResult sd = vsep.plan(g, gains, s, 10.0, no_deadline());
  ASSERT_EQ(sd.status, PlanStatus::kPathFound) << sd.message;
  EXPECT_EQ(sd.phase, PlanPhase::kSaliencyDriven);
  EXPECT_EQ(sd.path.size(), 2u);
  EXPECT_GT(sd.saliency_gain, 0.0);
}

/// The first plan of a fresh VSEP planner (seed 1) at mission time `now`.
PlanResult first_vsep_plan(const VoxelGrid& g, const GainSource& gains, const State4& s,
                           double now) {
  Planner p(config(PlannerMode::kVsep, 1));
  return p.plan(g, gains, s, now, no_deadline());
}

TEST(Planner, TheSaliencyDrivenPhaseSaysWhetherTheEnduranceOrTheWorkEndedIt) {
  VoxelGrid g = half_known(100.0);  // everything known: the saliency-driven phase at once
  const AnalyticGains gains(g);
  const State4 s{Vec3d(0.6, 0.6, 1.0), 0.0};
  const double endurance = config(PlannerMode::kVsep, 1).endurance_s;
  PlanResult r = first_vsep_plan(g, gains, s, 10.0);
  ASSERT_EQ(r.status, PlanStatus::kMissionOver) << r.message;
  EXPECT_FALSE(r.endurance_limited) << r.message;  // no salient voxel: the work is done

  // A salient voxel 8.7 m away, seen (AnalyticGains: within 4.5 m) only from nodes 4.2 m or
  // more from the robot, 34 s of travel or more, with 10 s of endurance left.
  const VoxelKey k{38, 28, 5};
  set(g, k, 2.0f);
  g.set_saliency(g.get_or_allocate(block_of(k)), local_index(k), 220.f, SaliencyState::kSalient,
                 0.f);
  r = first_vsep_plan(g, gains, s, endurance - 10.0);
  ASSERT_EQ(r.status, PlanStatus::kMissionOver) << r.message;
  EXPECT_EQ(r.phase, PlanPhase::kSaliencyDriven);
  EXPECT_TRUE(r.endurance_limited) << r.message;
  EXPECT_NE(r.message.find("beyond the endurance left"), std::string::npos) << r.message;

  r = first_vsep_plan(g, gains, s, 10.0);  // with the time to get there, the phase goes on
  EXPECT_EQ(r.status, PlanStatus::kPathFound) << r.message;

  r = first_vsep_plan(g, gains, s, endurance + 1.0);
  ASSERT_EQ(r.status, PlanStatus::kMissionOver) << r.message;
  EXPECT_TRUE(r.endurance_limited);
}

/// Salient voxels exist, but no view sees one (as when they are all occluded).
class UnseenSalientGains : public AnalyticGains {
 public:
  using AnalyticGains::AnalyticGains;
  void saliency_gains(std::span<const State4> views, std::span<double> out) const override {
    std::fill(out.begin(), out.end(), 0.0);
    (void)views;
  }
  bool any_salient() const override { return true; }
};

TEST(Planner, ASaliencyDrivenPhaseWithNothingInViewIsDoneUnlessExplorationIsOutOfReach) {
  const State4 s{Vec3d(0.6, 4.2, 1.0), 0.0};
  const double endurance = config(PlannerMode::kVsep, 1).endurance_s;
  const VoxelGrid known = half_known(100.0), half = half_known(7.0), unknown(room());

  // Everything known: nothing left to do, whatever the time left.
  PlanResult r = first_vsep_plan(known, UnseenSalientGains(known), s, endurance - 10.0);
  ASSERT_EQ(r.status, PlanStatus::kMissionOver) << r.message;
  EXPECT_EQ(r.phase, PlanPhase::kSaliencyDriven);
  EXPECT_FALSE(r.endurance_limited) << r.message;

  // Unknown space beyond x = 7 m, 30 s left: the endurance ends it.
  r = first_vsep_plan(half, UnseenSalientGains(half), s, endurance - 30.0);
  ASSERT_EQ(r.status, PlanStatus::kMissionOver) << r.message;
  EXPECT_EQ(r.phase, PlanPhase::kSaliencyDriven);
  EXPECT_TRUE(r.endurance_limited) << r.message;
  EXPECT_NE(r.message.find("unexplored space"), std::string::npos) << r.message;

  // Boxed in by unknown space: not the end of the mission.
  r = first_vsep_plan(unknown, UnseenSalientGains(unknown), {Vec3d(4, 3, 1), 0.0}, 10.0);
  EXPECT_EQ(r.status, PlanStatus::kNoAdmissiblePath) << r.message;

  // With yaw candidates that all score 0, a vertex takes a random one of them: the tree's
  // yaws stay spread over the circle (mean resultant length well below 1).
  PlannerConfig c = config(PlannerMode::kVsep, 1);
  c.saliency_driven.yaw_candidates = 8;
  Planner p(c);
  r = p.plan(known, UnseenSalientGains(known), s, 10.0, no_deadline());
  ASSERT_EQ(r.status, PlanStatus::kMissionOver) << r.message;
  ASSERT_GT(r.saliency_tree.size(), 50u);
  double cx = 0.0, cy = 0.0;
  for (std::size_t i = 1; i < r.saliency_tree.size(); ++i) {
    cx += std::cos(r.saliency_tree[i].state.yaw_rad);
    cy += std::sin(r.saliency_tree[i].state.yaw_rad);
  }
  EXPECT_LT(std::hypot(cx, cy) / static_cast<double>(r.saliency_tree.size() - 1),
            kMaxMeanResultantLength);
}

TEST(Planner, UnexploredSpaceOutOfReachOfTheEnduranceStartsTheSaliencyDrivenPhaseOrEndsNbvp) {
  // Unknown space only beyond x = 7 m (seen from x > 5 m), the robot at x = 0.6 m with 30 s
  // of endurance left (3.75 m of travel at 0.125 m/s): gain remains, but no branch that sees
  // it fits t_r.
  VoxelGrid g = half_known(7.0);
  const VoxelKey k{3, 25, 5};  // a salient voxel 1 m from the robot
  set(g, k, 2.0f);
  g.set_saliency(g.get_or_allocate(block_of(k)), local_index(k), 220.f, SaliencyState::kSalient,
                 0.f);
  const AnalyticGains gains(g);
  const State4 s{Vec3d(0.6, 4.2, 1.0), 0.0};
  PlannerConfig c = config(PlannerMode::kNbvp, 1);
  const double now = c.endurance_s - 30.0;
  Planner nbvp(c);
  const PlanResult n = nbvp.plan(g, gains, s, now, no_deadline());
  // NBVP has no second phase: the endurance ends its mission.
  EXPECT_EQ(n.status, PlanStatus::kMissionOver) << n.message;
  EXPECT_TRUE(n.endurance_limited);
  EXPECT_FALSE(n.has_path());
  EXPECT_EQ(nbvp.phase(), PlanPhase::kExploration);

  Planner vsep(config(PlannerMode::kVsep, 1));
  const PlanResult v = vsep.plan(g, gains, s, now, no_deadline());
  EXPECT_EQ(vsep.phase(), PlanPhase::kSaliencyDriven);
  ASSERT_EQ(v.status, PlanStatus::kPathFound) << v.message;
  EXPECT_EQ(v.phase, PlanPhase::kSaliencyDriven);
  EXPECT_GT(v.saliency_gain, 0.0);
  EXPECT_LE(travel_time_s(v.path.front(), v.path.back(), c.motion), 30.0);
}

TEST(Planner, StatusesForBadInputAndSpentEndurance) {
  const VoxelGrid g = half_known(4.0);
  const AnalyticGains gains(g);
  Planner p(config(PlannerMode::kVsep, 1));
  EXPECT_EQ(p.plan(g, gains, {Vec3d(NAN, 1, 1), 0.0}, 0.0, no_deadline()).status,
            PlanStatus::kInvalidInput);
  EXPECT_EQ(p.plan(g, gains, {Vec3d(-5, 1, 1), 0.0}, 0.0, no_deadline()).status,
            PlanStatus::kInvalidInput);
  EXPECT_EQ(p.plan(g, gains, {Vec3d(1, 3, 1), 0.0}, 301.0, no_deadline()).status,
            PlanStatus::kMissionOver);
  // Boxed in by unknown space: nothing is collision-free.
  const VoxelGrid unknown(room());
  const AnalyticGains g2(unknown);
  EXPECT_EQ(p.plan(unknown, g2, {Vec3d(4, 3, 1), 0.0}, 0.0, no_deadline()).status,
            PlanStatus::kNoAdmissiblePath);
}

TEST(Planner, ADeadlineInThePastReturnsPromptly) {
  const VoxelGrid g = half_known(4.0);
  const AnalyticGains gains(g);
  PlannerConfig cfg = config(PlannerMode::kVsep, 2);
  cfg.exploration.n_min = 100;  // the tree cannot finish in its first batch
  Planner p(cfg);
  const auto t0 = SteadyClock::now();
  const PlanResult r = p.plan(g, gains, {Vec3d(1, 3, 1), 0.0}, 0.0, t0);
  const double ms = std::chrono::duration<double, std::milli>(SteadyClock::now() - t0).count();
  EXPECT_LT(ms,
            kMaxPromptReturn_ms);  // one batch at most; the Engine test checks the 5 ms contract
  EXPECT_TRUE(r.status == PlanStatus::kDeadlineBestSoFar ||
              r.status == PlanStatus::kNoAdmissiblePath)
      << to_string(r.status);
}

// --- the chosen branches are the argmax of scores recomputed from the returned trees -------
// (issue 28: the regression goldens are the planner's own output; this recomputes every
// node's gain, length and score from its definition, with the analytic gains, and checks
// the selection rule of each tree.)

/// gains(view) of one state.
double one_gain(const GainSource& gains, const State4& s, bool exploration) {
  double out = 0.0;
  if (exploration)
    gains.exploration_gains(std::span<const State4>(&s, 1), std::span<double>(&out, 1));
  else
    gains.saliency_gains(std::span<const State4>(&s, 1), std::span<double>(&out, 1));
  return out;
}

/// Checks node i's length (parent's + the edge) and gain against their definitions.
void expect_node_defined(const Tree& t, std::size_t i, const GainSource& gains, bool exploration) {
  const TreeNode& n = t[i];
  ASSERT_GE(n.parent, 0) << i;
  const TreeNode& parent = t[static_cast<std::size_t>(n.parent)];
  EXPECT_NEAR(n.length_m, parent.length_m + (n.state.position - parent.state.position).norm(),
              kLengthSlack_m)
      << "node " << i;
  EXPECT_NEAR(n.gain, one_gain(gains, n.state, exploration),
              kGainRelTolerance * std::max(1.0, n.gain))
      << "node " << i;
}

TEST(Planner, TheExplorationBranchIsTheArgmaxOfTheDiscountedGainsRecomputed) {
  const VoxelGrid g = half_known(4.0);
  const AnalyticGains gains(g);
  for (const PlannerMode mode : {PlannerMode::kNbvp, PlannerMode::kVsep})
    for (uint64_t seed = 1; seed <= 5; ++seed) {
      const PlannerConfig cfg = config(mode, seed);
      Planner p(cfg);
      const State4 s{Vec3d(1.0, 3.0, 1.0), 0.2};
      const PlanResult r = p.plan(g, gains, s, 0.0, no_deadline());
      ASSERT_EQ(r.status, PlanStatus::kPathFound) << r.message;
      const Tree& t = r.exploration_tree;
      ASSERT_GT(t.size(), 10u);
      // Alg. 1 l. 8-11: score = parent's + gain e^(-lambda c(sigma)); the best is the first
      // node of the highest score among those within the endurance (here all: t_r = 300 s).
      int32_t best = -1;
      double best_score = 0.0;
      for (std::size_t i = 1; i < t.size(); ++i) {
        expect_node_defined(t, i, gains, true);
        const TreeNode& n = t[i];
        const double score = t[static_cast<std::size_t>(n.parent)].score +
                             n.gain * std::exp(-cfg.exploration.lambda * n.length_m);
        EXPECT_NEAR(n.score, score, kGainRelTolerance * std::max(1.0, score)) << "node " << i;
        if (n.time_s <= cfg.endurance_s && n.score > best_score) {
          best_score = n.score;
          best = static_cast<int32_t>(i);
        }
      }
      ASSERT_GT(best, 0);
      EXPECT_EQ(r.best_exploration_node, best) << "seed " << seed;
      EXPECT_EQ(r.exploration_gain, best_score);
      // ξ_RH is the first node of that branch (the receding horizon).
      const std::vector<int32_t> branch = t.path_to(best);
      ASSERT_GE(branch.size(), 2u);
      EXPECT_EQ(r.path.back().position, t[static_cast<std::size_t>(branch[1])].state.position);
    }
}

TEST(Planner, TheSecondLayerBranchIsTheArgmaxOfEquationElevenOverTheAdmissibleBranches) {
  const VoxelGrid g = with_poster();
  const AnalyticGains gains(g);
  int bent = 0;
  for (uint64_t seed = 1; seed <= 8; ++seed) {
    PlannerConfig cfg = config(PlannerMode::kVsep, seed);
    cfg.saliency.gain_sample_period_s = 0.0;  // vertex gains: eq. (11) as the paper sums it
    Planner p(cfg);
    const State4 s{Vec3d(1.0, 2.0, 1.0), 0.0};
    const PlanResult r = p.plan(g, gains, s, 0.0, no_deadline());
    ASSERT_TRUE(r.has_path()) << r.message;
    const Tree& t = r.saliency_tree;
    if (t.size() < 2) continue;  // no room for a detour this seed
    const State4 xi_RH = r.path.back();
    const double straight = (xi_RH.position - s.position).norm();
    const double d_S_max = std::max(straight, cfg.motion.v_t_m_s * r.t_S_max_s);
    const double gain_RH = one_gain(gains, xi_RH, false);
    EXPECT_NEAR(r.straight_saliency_gain, gain_RH, kGainRelTolerance * std::max(1.0, gain_RH));
    const CollisionChecker cc(g, cfg.collision, s.position);
    // Alg. 1 l. 25-32: admissible = in S_xiRH, the exact connection to xi_RH free and within
    // d_S^max; SaliencyGain = the branch's vertex gains + xi_RH's; the first highest wins,
    // and only if it beats the straight edge.
    int32_t best = -1;
    double best_score = gain_RH;
    int admissible = 1;
    for (std::size_t i = 1; i < t.size(); ++i) {
      expect_node_defined(t, i, gains, false);
      const TreeNode& n = t[i];
      const double score = t[static_cast<std::size_t>(n.parent)].score + n.gain;
      EXPECT_NEAR(n.score, score, kGainRelTolerance * std::max(1.0, score)) << "node " << i;
      if ((n.state.position - xi_RH.position).norm() > cfg.saliency.local_set_radius_m) continue;
      if (n.length_m + (xi_RH.position - n.state.position).norm() > d_S_max + 1e-9) continue;
      if (!cc.segment_free(n.state.position, xi_RH.position)) continue;
      ++admissible;
      if (n.score + gain_RH > best_score) {
        best_score = n.score + gain_RH;
        best = static_cast<int32_t>(i);
      }
    }
    EXPECT_EQ(r.admissible_branches, admissible) << "seed " << seed;
    EXPECT_NEAR(r.saliency_gain, best_score, kGainRelTolerance * std::max(1.0, best_score));
    if (best < 0) {
      EXPECT_EQ(r.path.size(), 2u) << "seed " << seed;  // the straight edge stays
      continue;
    }
    ++bent;
    const std::vector<int32_t> branch = t.path_to(best);
    ASSERT_EQ(r.path.size(), branch.size() + 1) << "seed " << seed;  // root ... n, then xi_RH
    for (std::size_t k = 0; k < branch.size(); ++k)
      EXPECT_EQ(r.path[k].position, t[static_cast<std::size_t>(branch[k])].state.position);
  }
  EXPECT_GT(bent, 0) << "no seed chose a detour: the test checked only the straight edge";
}

TEST(Planner, TheSaliencyDrivenBranchIsTheArgmaxOfEquationElevenWithinTheEndurance) {
  VoxelGrid g = half_known(100.0);  // everything known: the saliency-driven phase at once
  make_salient(g, {20, 15, 5});
  const AnalyticGains gains(g);
  for (uint64_t seed = 1; seed <= 4; ++seed) {
    PlannerConfig cfg = config(PlannerMode::kVsep, seed);
    cfg.saliency.gain_sample_period_s = 0.0;
    Planner p(cfg);
    const State4 s{Vec3d(1.0, 1.0, 1.0), 0.0};
    const double now_s = 250.0;  // t_r = 50 s: some nodes lie beyond it
    const PlanResult r = p.plan(g, gains, s, now_s, no_deadline());
    ASSERT_EQ(r.phase, PlanPhase::kSaliencyDriven);
    ASSERT_EQ(r.status, PlanStatus::kPathFound) << r.message;
    const Tree& t = r.saliency_tree;
    int32_t best = -1;
    double best_score = 0.0;
    for (std::size_t i = 1; i < t.size(); ++i) {
      expect_node_defined(t, i, gains, false);
      const TreeNode& n = t[i];
      const double score = t[static_cast<std::size_t>(n.parent)].score + n.gain;
      EXPECT_NEAR(n.score, score, kGainRelTolerance * std::max(1.0, score)) << "node " << i;
      if (n.time_s <= cfg.endurance_s - now_s && n.score > best_score) {
        best_score = n.score;
        best = static_cast<int32_t>(i);
      }
    }
    ASSERT_GT(best, 0);
    EXPECT_EQ(r.saliency_gain, best_score) << "seed " << seed;
    // The endurance rule decides: some node beyond t_r scores higher than the chosen one.
    bool beyond = false;
    for (std::size_t i = 1; i < t.size(); ++i)
      beyond = beyond || (t[i].time_s > cfg.endurance_s - now_s && t[i].score > best_score);
    EXPECT_TRUE(beyond) << "seed " << seed << ": t_r never mattered";
    // The path heads along that branch: its waypoints are the branch's first nodes.
    const std::vector<int32_t> branch = t.path_to(best);
    ASSERT_GE(r.path.size(), 2u);
    ASSERT_LE(r.path.size(), branch.size());
    for (std::size_t k = 0; k < r.path.size(); ++k)
      EXPECT_EQ(r.path[k].position, t[static_cast<std::size_t>(branch[k])].state.position);
  }
}

}  // namespace
}  // namespace vsep
