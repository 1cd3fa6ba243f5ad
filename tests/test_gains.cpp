// Gain kernels on small hand-made maps: the definitions (what blocks, what counts), the
// formulas, errors, and bit-identical results for any thread count.

#include <gtest/gtest.h>
#include <tbb/task_arena.h>

#include <cstring>
#include <numbers>
#include <random>
#include <vector>

#include "support/gain_maps.hpp"
#include "support/gain_reference.hpp"
#include "support/test_paths.hpp"
#include "vsep/engine/planner/branch_gain.hpp"
#include "vsep/io/map_file.hpp"
#include "vsep/kernels/gains.hpp"

namespace vsep {
namespace {

constexpr double kR = 0.2;
// Saliency gains from different evaluation paths (batch / single / by hand), relative:
// the same terms summed in a different order.
constexpr double kBatchRelTolerance = 1e-12;
// Hand values of the A_p term quoted to three decimals (0.818, 0.164) or 4 (0.0171).
constexpr double kHandValueTolerance = 1e-3;
constexpr double kSmallHandValueTolerance = 1e-4;
// 1.857 m is the quoted (rounded) half-gain distance: 200 -> 100 up to that rounding.
constexpr double kHalfGainTolerance = 0.05;

GridConfig room_config() {
  GridConfig c;
  c.resolution_m = kR;
  c.bounds = {Vec3d(0, 0, 0), Vec3d(8, 8, 4)};
  return c;
}

GainConfig level_camera() {  // no pitch: the optical axis is the body x axis
  GainConfig c;
  c.resolution_m = kR;
  c.camera.pitch_down_rad = 0.0;
  return c;
}

void set_voxel(VoxelGrid& g, const VoxelKey& k, VoxelState s) {
  const uint32_t b = g.get_or_allocate(block_of(k));
  g.set_log_odds(b, local_index(k), is_occupied(s) ? g.log_odds_max() : g.log_odds_min());
  if (s == VoxelState::kOccupiedSalient || s == VoxelState::kOccupiedInhibited)
    g.set_saliency(
        b, local_index(k), 200.0f,
        s == VoxelState::kOccupiedSalient ? SaliencyState::kSalient : SaliencyState::kInhibited,
        0.0f);
}

void fill(VoxelGrid& g, VoxelKey lo, VoxelKey hi, VoxelState s) {
  for (int32_t z = lo.z; z <= hi.z; ++z)
    for (int32_t y = lo.y; y <= hi.y; ++y)
      for (int32_t x = lo.x; x <= hi.x; ++x)
        set_voxel(g, {x, y, z}, s);
}

// Viewpoint at the centre of voxel (5, 20, 10), looking along +x.
const State4 kXi{Vec3d(1.1, 4.1, 2.1), 0.0};

TEST(ExplorationGain, AVoxelNeverBlocksItselfButShadowsWhatIsBehind) {
  VoxelGrid g(room_config());
  const GainEvaluator eval(level_camera());
  const ExplorationCounts empty = eval.exploration_counts(g, kXi);
  set_voxel(g, {15, 20, 10}, VoxelState::kOccupiedNormal);  // 2 m ahead on the optical axis
  const ExplorationCounts fast = eval.exploration_counts(g, kXi);
  const ExplorationCounts ref = test::reference_exploration_counts(g, level_camera(), kXi);
  EXPECT_EQ(fast.occupied, 1u);
  EXPECT_EQ(ref.occupied, 1u);
  // Every voxel on the axis behind it is hidden: at least the 10 up to 4.5 m.
  EXPECT_LE(fast.unknown + 10, empty.unknown);
  EXPECT_LE(ref.unknown + 10, empty.unknown);
  EXPECT_EQ(fast.free, 0u);
}

TEST(ExplorationGain, UnknownDoesNotBlockOccupiedDoes) {
  VoxelGrid g(room_config());
  const GainEvaluator eval(level_camera());
  const ExplorationCounts empty = eval.exploration_counts(g, kXi);
  // Free corridor up to x = 3 m, then unknown: everything still visible.
  fill(g, {5, 10, 5}, {14, 30, 15}, VoxelState::kFree);
  const ExplorationCounts corridor = eval.exploration_counts(g, kXi);
  EXPECT_EQ(corridor.total(), empty.total());
  EXPECT_GT(corridor.free, 0u);
  EXPECT_EQ(corridor, test::reference_exploration_counts(g, level_camera(), kXi));
  // A wall at x = 3.0-3.2 m covering the field of view: nothing unknown beyond it is seen.
  fill(g, {15, 0, 0}, {15, 39, 19}, VoxelState::kOccupiedNormal);
  const ExplorationCounts walled = eval.exploration_counts(g, kXi);
  const ExplorationCounts ref = test::reference_exploration_counts(g, level_camera(), kXi);
  EXPECT_EQ(walled.unknown, ref.unknown);  // the voxels around the free corridor, before the wall
  EXPECT_EQ(walled.free, ref.free);
  EXPECT_GT(walled.occupied, 0u);
  EXPECT_NEAR(walled.occupied, ref.occupied,
              0.05 * ref.occupied);  // oblique wall voxels: see gains.hpp
  std::printf("wall voxels seen: fast %u, reference %u\n", walled.occupied, ref.occupied);
}

TEST(ExplorationGain, OnlyVoxelsInsideTheBoundsCount) {
  // Looking out of V^E through its face at x = 8 m: unknown voxels beyond are not explorable.
  VoxelGrid g(room_config());
  GridConfig wide = room_config();
  wide.bounds.max.x() = 20.0;
  const VoxelGrid g_wide(wide);
  const GainEvaluator eval(level_camera());
  const State4 xi{Vec3d(6.5, 4.1, 2.1), 0.0};
  const ExplorationCounts inside = eval.exploration_counts(g, xi);
  const ExplorationCounts all = eval.exploration_counts(g_wide, xi);
  EXPECT_EQ(inside, test::reference_exploration_counts(g, level_camera(), xi));
  EXPECT_LT(inside.unknown, all.unknown / 4);
  EXPECT_GT(inside.unknown, 0u);
}

TEST(ExplorationGain, WeightsScaleTheCountsByTheVoxelVolume) {
  VoxelGrid g(room_config());
  fill(g, {5, 10, 5}, {14, 30, 15}, VoxelState::kFree);
  fill(g, {15, 0, 0}, {15, 39, 9}, VoxelState::kOccupiedNormal);  // lower half of a wall
  GainConfig c = level_camera();
  c.weights = {1.0, 2.0, 3.0};
  const GainEvaluator eval(c);
  const ExplorationCounts n = eval.exploration_counts(g, kXi);
  ASSERT_GT(n.unknown * n.free * n.occupied, 0u);
  EXPECT_DOUBLE_EQ(eval.exploration_gain(g, kXi),
                   kR * kR * kR * (n.unknown + 2.0 * n.occupied + 3.0 * n.free));
  const GainEvaluator defaults(level_camera());
  EXPECT_DOUBLE_EQ(defaults.exploration_gain(g, kXi), kR * kR * kR * n.unknown);
}

// The batch scan reads a row's dense part sixteen class bytes at a time and decides the set
// bits of the weighted classes (src/gains/line_of_sight.hpp, row_classes). Known space only in x
// < 4.8 m (three blocks, so the dense copy ends at x = 5.0 m with its margin), a tenth of it left
// unknown and a few percent occupied: from viewpoints at x = 0.5 .. 7.5 m, in the copy and beyond
// it, at eight yaws, the rows' dense parts start and end at every offset of the sixteen-voxel
// chunks. With every class weighted and with the default weights (unknown only), the batch counts
// what the definition counts.
TEST(ExplorationGain, DenseRowsTakenSixteenVoxelsAtATimeCountWhatTheDefinitionCounts) {
  VoxelGrid g(room_config());
  std::mt19937_64 rng(21);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  for (int32_t z = 0; z < 20; ++z)
    for (int32_t y = 0; y < 40; ++y)
      for (int32_t x = 0; x < 24; ++x) {
        const double p = u(rng);
        if (p < 0.1) continue;  // unknown
        set_voxel(g, {x, y, z}, p < 0.14 ? VoxelState::kOccupiedNormal : VoxelState::kFree);
      }
  GainConfig all = test::table_i_gain_config(kR);
  all.weights = {1.0, 1024.0, 1048576.0};  // the volume encodes each class's count
  const GainConfig unknown_only = test::table_i_gain_config(kR);
  const GainEvaluator eval_all(all), eval_unknown(unknown_only);
  std::vector<State4> xi;
  std::uniform_real_distribution<double> y(0.5, 7.5), z(0.5, 3.5);
  for (int i = 0; i < 15; ++i)
    for (int yaw = 0; yaw < 8; ++yaw)
      xi.push_back({Vec3d(0.5 + 0.5 * i + 0.1 * u(rng), y(rng), z(rng)),
                    -std::numbers::pi + yaw * 0.25 * std::numbers::pi + 0.1 * u(rng)});
  const PreparedGrid prepared(g);
  std::vector<double> batch_all(xi.size()), batch_unknown(xi.size());
  eval_all.exploration_gains(prepared, xi, batch_all);
  eval_unknown.exploration_gains(prepared, xi, batch_unknown);
  uint64_t counted[3] = {0, 0, 0};
  for (std::size_t i = 0; i < xi.size(); ++i) {
    const ExplorationCounts ref = test::reference_exploration_counts(g, all, xi[i]);
    ASSERT_EQ(batch_all[i], exploration_volume(ref, all.weights, kR)) << i;
    ASSERT_EQ(batch_unknown[i], exploration_volume(ref, unknown_only.weights, kR)) << i;
    counted[0] += ref.unknown, counted[1] += ref.free, counted[2] += ref.occupied;
  }
  // Every class is seen, in number.
  EXPECT_GT(counted[0], 10000u);
  EXPECT_GT(counted[1], 10000u);
  EXPECT_GT(counted[2], 1000u);
}

// The shadow scan splats a 4^3 brick of occupied voxels as one box where every corner of the
// box lies more than half a voxel diagonal in front of the camera plane, and the voxels of any
// other brick one by one (src/gains/shadow_scan.cpp). Bricks with gaps (two opposite corner
// voxels of one brick; a wall with a hole), seen from viewpoints on, next to and away from a
// brick face, with the nearest corner on either side of that limit, level and pitched down:
// the single calls (hash map) and the batches (dense copy) count what the definition counts,
// and the saliency gains, whose walks start at the salient voxels, agree with theirs.
TEST(ExplorationGain, SparseBricksSplattedWholeOrByVoxelKeepTheDefinitionsCounts) {
  VoxelGrid g(room_config());
  fill(g, {0, 0, 0}, {23, 39, 19}, VoxelState::kFree);       // free up to x = 4.8 m, unknown beyond
  set_voxel(g, {20, 16, 8}, VoxelState::kOccupiedNormal);    // brick [20, 23] x [16, 19] x [8, 11]:
  set_voxel(g, {23, 19, 11}, VoxelState::kOccupiedSalient);  // two opposite corners only
  fill(g, {24, 20, 4}, {24, 27, 11}, VoxelState::kOccupiedNormal);  // a wall at x = 4.8 m ...
  set_voxel(g, {24, 23, 7}, VoxelState::kFree);                     // ... with a hole
  fill(g, {24, 24, 8}, {24, 25, 9}, VoxelState::kOccupiedSalient);  // ... and a poster
  set_voxel(g, {12, 12, 6}, VoxelState::kOccupiedNormal);           // loose voxels in the room
  set_voxel(g, {13, 25, 9}, VoxelState::kOccupiedNormal);
  const double half_diag = 0.5 * std::sqrt(3.0) * kR;
  std::vector<State4> xi;
  for (const double t : {0.0, 1e-7, 0.5 * half_diag, half_diag - 1e-9, half_diag + 1e-9,
                         2.0 * half_diag, 0.5, 1.0, 2.5})  // in front of the brick's face x = 4 m
    for (const double y : {3.2, 3.5, 3.6, 4.0, 4.7})
      for (const double z : {1.6, 2.0, 2.3})
        for (const double yaw : {0.0, 0.3, -0.5, std::numbers::pi / 2})
          xi.push_back({Vec3d(4.0 - t, y, z), yaw});
  GainConfig pitched = level_camera();
  pitched.camera.pitch_down_rad = deg_to_rad(17.5);
  for (const GainConfig& config : {level_camera(), pitched}) {
    const GainEvaluator eval(config);
    std::vector<double> batch(xi.size()), batch_sal(xi.size());
    eval.exploration_gains(PreparedGrid(g), xi, batch);
    eval.saliency_gains(PreparedGrid(g), xi, batch_sal);
    std::size_t seen = 0, salient = 0;
    for (std::size_t i = 0; i < xi.size(); ++i) {
      const ExplorationCounts ref = test::reference_exploration_counts(g, config, xi[i]);
      ASSERT_EQ(eval.exploration_counts(g, xi[i]), ref) << i;
      ASSERT_EQ(batch[i], exploration_volume(ref, config.weights, kR)) << i;
      seen += ref.unknown > 0 && ref.occupied > 0 ? 1 : 0;
      // The saliency gain: the same sum up to its order and libm's exp.
      const double sal = test::reference_saliency_gain(g, config, xi[i]);
      ASSERT_NEAR(eval.saliency_gain(g, xi[i]), sal, kBatchRelTolerance * std::max(1.0, sal)) << i;
      ASSERT_NEAR(batch_sal[i], sal, kBatchRelTolerance * std::max(1.0, sal)) << i;
      salient += sal > 0.0 ? 1 : 0;
    }
    EXPECT_GT(seen, xi.size() / 2);  // most views see both occluders and unknown space
    EXPECT_GT(salient, xi.size() / 4);
    // The ray-set kernel is not exact, but its shortcuts must not change what it counts
    // (as in test_gains_maps, CountsAreUnchangedWhenEveryReachedVoxelIsWalked).
    GainConfig rays_config = config;
    rays_config.exploration_kernel = ExplorationKernel::kRays;
    GainEvaluator rays(rays_config), rays_checked(rays_config);
    GainEvaluatorTestAccess::check_every_count(rays_checked, true);
    std::vector<double> a(xi.size()), b(xi.size());
    rays.exploration_gains(PreparedGrid(g), xi, a);
    rays_checked.exploration_gains(PreparedGrid(g), xi, b);
    for (std::size_t i = 0; i < xi.size(); ++i) {
      ASSERT_EQ(rays.exploration_counts(g, xi[i]), rays_checked.exploration_counts(g, xi[i])) << i;
      ASSERT_EQ(a[i], b[i]) << i;
    }
  }
}

// The branch recursion is the planner's (planner/branch_gain.hpp); λ = 0.5 is Table I's.
constexpr double kLambda = 0.5;

TEST(ExplorationGain, BranchRecursionDiscountsByTheCost) {
  EXPECT_DOUBLE_EQ(exploration_branch_gain(2.0, 3.0, 1.0, kLambda), 2.0 + 3.0 * std::exp(-0.5));
  EXPECT_DOUBLE_EQ(exploration_branch_gain(2.0, 3.0, 0.0, kLambda), 5.0);
  EXPECT_DOUBLE_EQ(exploration_branch_gain(0.0, 3.0, 2.0, 1.0), 3.0 * std::exp(-2.0));
  // Along a branch root -> n1 -> n2 with edge costs 1.5 and 2.0.
  const double g1 = exploration_branch_gain(0.0, 4.0, 1.5, kLambda);
  const double g2 = exploration_branch_gain(g1, 6.0, 2.0, kLambda);
  EXPECT_DOUBLE_EQ(g2, 4.0 * std::exp(-0.75) + 6.0 * std::exp(-1.0));
}

TEST(SaliencyGain, TheApTermIsAGaussianFallOffOfAboutTwoMetres) {
  const GainConfig c;  // τ = 1e5, f_x f_y ≈ 4.97e5
  EXPECT_NEAR(saliency_term(1.0, 1.0, c.tau, c.fx, c.fy), 0.818, kHandValueTolerance);
  EXPECT_NEAR(saliency_term(1.0, 9.0, c.tau, c.fx, c.fy), 0.164, kHandValueTolerance);
  EXPECT_NEAR(saliency_term(1.0, 4.5 * 4.5, c.tau, c.fx, c.fy), 0.0171, kSmallHandValueTolerance);
  EXPECT_NEAR(saliency_term(200.0, 1.857 * 1.857, c.tau, c.fx, c.fy), 100.0, kHalfGainTolerance);
}

struct SalientCase {
  const char* what;
  void (*setup)(VoxelGrid&);
  bool visible;
};

const VoxelKey kTarget{15, 20, 10};  // 2 m ahead on the optical axis

void clear_path(VoxelGrid& g) {
  fill(g, {4, 19, 9}, {14, 21, 11}, VoxelState::kFree);
}

class SaliencyVisibility : public ::testing::TestWithParam<SalientCase> {};

TEST_P(SaliencyVisibility, MatchesTheDefinition) {
  VoxelGrid g(room_config());
  GetParam().setup(g);
  const GainEvaluator eval(level_camera());
  const double z_sq = (g.center_of(kTarget) - kXi.position).squaredNorm();
  const GainConfig c = level_camera();
  const double expected = GetParam().visible ? saliency_term(200.0, z_sq, c.tau, c.fx, c.fy) : 0.0;
  EXPECT_DOUBLE_EQ(eval.saliency_gain(g, kXi), expected) << GetParam().what;
  EXPECT_DOUBLE_EQ(test::reference_saliency_gain(g, c, kXi), expected) << GetParam().what;
}

INSTANTIATE_TEST_SUITE_P(
    Cases, SaliencyVisibility,
    ::testing::Values(
        SalientCase{"through free space",
                    [](VoxelGrid& g) {
                      clear_path(g);
                      set_voxel(g, kTarget, VoxelState::kOccupiedSalient);
                    },
                    true},
        SalientCase{"unknown voxels block",
                    [](VoxelGrid& g) {  // the slab x = 10 is never updated: unknown
                      fill(g, {4, 19, 9}, {9, 21, 11}, VoxelState::kFree);
                      fill(g, {11, 19, 9}, {14, 21, 11}, VoxelState::kFree);
                      set_voxel(g, kTarget, VoxelState::kOccupiedSalient);
                    },
                    false},
        SalientCase{"occupied voxels block",
                    [](VoxelGrid& g) {
                      clear_path(g);
                      set_voxel(g, {12, 20, 10}, VoxelState::kOccupiedNormal);
                      set_voxel(g, kTarget, VoxelState::kOccupiedSalient);
                    },
                    false},
        SalientCase{"inhibited voxels do not count",
                    [](VoxelGrid& g) {
                      clear_path(g);
                      set_voxel(g, kTarget, VoxelState::kOccupiedInhibited);
                    },
                    false},
        SalientCase{"a salient label on a free voxel does not count",
                    [](VoxelGrid& g) {
                      clear_path(g);
                      set_voxel(g, kTarget, VoxelState::kFree);
                      const uint32_t b = *g.block_index(block_of(kTarget));
                      g.set_saliency(b, local_index(kTarget), 200.0f, SaliencyState::kSalient,
                                     0.0f);
                    },
                    false},
        SalientCase{"out of the field of view",
                    [](VoxelGrid& g) {
                      fill(g, {4, 4, 9}, {14, 36, 11}, VoxelState::kFree);
                      set_voxel(g, {8, 35, 10}, VoxelState::kOccupiedSalient);  // 60° to the left
                    },
                    false},
        SalientCase{"beyond d_max",
                    [](VoxelGrid& g) {
                      fill(g, {4, 19, 9}, {29, 21, 11}, VoxelState::kFree);
                      set_voxel(g, {30, 20, 10}, VoxelState::kOccupiedSalient);  // 5 m
                    },
                    false}),
    [](const auto& param_info) {
      std::string n = param_info.param.what;
      for (char& ch : n)
        if (ch == ' ' || ch == '^') ch = '_';
      return n;
    });

TEST(SaliencyGain, SumsOverVisibleSalientVoxels) {
  VoxelGrid g(room_config());
  fill(g, {4, 10, 5}, {16, 30, 15}, VoxelState::kFree);
  const GainConfig c = level_camera();
  double expected = 0.0;
  for (const VoxelKey& k : {VoxelKey{17, 20, 10}, VoxelKey{17, 24, 11}, VoxelKey{17, 16, 8}}) {
    set_voxel(g, k, VoxelState::kOccupiedSalient);
    expected +=
        saliency_term(200.0, (g.center_of(k) - kXi.position).squaredNorm(), c.tau, c.fx, c.fy);
  }
  const GainEvaluator eval(c);
  EXPECT_NEAR(eval.saliency_gain(g, kXi), expected, kBatchRelTolerance * expected);
}

TEST(GainEvaluator, RejectsBadConfigsAndMismatchedInputs) {
  auto expect_field = [](GainConfig c, const char* field) {
    try {
      const GainEvaluator e(c);
      ADD_FAILURE() << "accepted bad " << field;
    } catch (const std::invalid_argument& e) {
      EXPECT_NE(std::string(e.what()).find(field), std::string::npos) << e.what();
    }
  };
  GainConfig c;
  c.resolution_m = 0.0;
  expect_field(c, "resolution_m");
  c = {};
  c.tau = -1.0;
  expect_field(c, "tau");
  c = {};
  c.fx = std::nan("");
  expect_field(c, "fx");
  c = {};
  c.weights.free = INFINITY;
  expect_field(c, "weights");
  c = {};
  c.camera.fov_horizontal_rad = -1.0;
  expect_field(c, "camera.fov_horizontal_rad");
  c = {};
  c.resolution_m = 0.01;  // 4.5 m / 0.01 m = 450 voxels of range: too large a visited cube
  expect_field(c, "max_range_m / resolution_m");

  const GainEvaluator eval(GainConfig{});
  GridConfig other = room_config();
  other.resolution_m = 0.1;
  const VoxelGrid fine(other);
  EXPECT_THROW((void)eval.exploration_gain(fine, kXi), std::invalid_argument);
  EXPECT_THROW((void)eval.saliency_gain(fine, kXi), std::invalid_argument);
  const VoxelGrid g(room_config());
  std::vector<State4> xi(3, kXi);
  std::vector<double> out(2);
  EXPECT_THROW(eval.exploration_gains(g, xi, out), std::invalid_argument);
  EXPECT_THROW(eval.saliency_gains(g, xi, out), std::invalid_argument);
}

TEST(GainEvaluator, ViewpointsThatSeeNothingGetZero) {
  VoxelGrid g(room_config());
  set_voxel(g, kTarget, VoxelState::kOccupiedSalient);
  const GainEvaluator eval(GainConfig{});
  for (const State4& xi : {State4{Vec3d(std::nan(""), 1, 1), 0.0}, State4{Vec3d(1, 1, 1), INFINITY},
                           State4{Vec3d(1e12, 0, 0), 0.0}, State4{Vec3d(-40, 4, 2), 0.0}}) {
    EXPECT_EQ(eval.exploration_gain(g, xi), 0.0);
    EXPECT_EQ(eval.saliency_gain(g, xi), 0.0);
  }
  std::vector<double> out(1, -1.0);
  const State4 bad{Vec3d(std::nan(""), 0, 0), 0.0};
  eval.exploration_gains(g, std::span<const State4>(&bad, 1), out);
  EXPECT_EQ(out[0], 0.0);
}

TEST(GainEvaluator, BatchesAreBitIdenticalForOneAndTwoThreadsAndMatchSingleCalls) {
  const VoxelGrid grid = io::load_map(test::data_path("maps/box_room_half.vsepmap"));
  const GainEvaluator eval(test::table_i_gain_config(grid.resolution()));
  // More viewpoints than the 255 epochs of the visited set, so that it wraps around.
  const std::vector<State4> xi = test::sample_free_viewpoints(grid, 300, 99);
  auto run = [&](int threads, std::vector<double>& expl, std::vector<double>& sal) {
    expl.assign(xi.size(), -1.0);
    sal.assign(xi.size(), -1.0);
    tbb::task_arena arena(threads);
    arena.execute([&] {
      eval.exploration_gains(grid, xi, expl);
      eval.saliency_gains(grid, xi, sal);
    });
  };
  std::vector<double> e1, s1, e2, s2;
  run(1, e1, s1);
  run(2, e2, s2);
  EXPECT_EQ(std::memcmp(e1.data(), e2.data(), e1.size() * sizeof(double)), 0);
  EXPECT_EQ(std::memcmp(s1.data(), s2.data(), s1.size() * sizeof(double)), 0);
  double total_e = 0.0, total_s = 0.0;
  for (std::size_t i = 0; i < xi.size(); ++i) {
    ASSERT_EQ(eval.exploration_gain(grid, xi[i]), e1[i]) << i;
    ASSERT_EQ(eval.saliency_gain(grid, xi[i]), s1[i]) << i;
    total_e += e1[i];
    total_s += s1[i];
  }
  EXPECT_GT(total_e, 0.0);
  EXPECT_GT(total_s, 0.0);
  // A PreparedGrid (dense classes, built once) gives the same bits as the grid overloads.
  const PreparedGrid prepared(grid);
  std::vector<double> ep(xi.size()), sp(xi.size());
  tbb::task_arena(2).execute([&] {
    eval.exploration_gains(prepared, xi, ep);
    eval.saliency_gains(prepared, xi, sp);
  });
  EXPECT_EQ(std::memcmp(ep.data(), e1.data(), ep.size() * sizeof(double)), 0);
  EXPECT_EQ(std::memcmp(sp.data(), s1.data(), sp.size() * sizeof(double)), 0);
}

// The batches' saliency walks read the dense copy directly and never leave it: a walk from
// a salient voxel stops at its first voxel that is not free, every free voxel lies in an
// allocated block, and the copy has a voxel of margin around them. A poster with free space
// behind it up to the box's face (x = 6.4 m), the margin (x = 6.4 .. 6.6 m, unknown) and no
// block beyond: viewpoints in free space see it; from the margin and beyond, the walks cross
// the free voxels and stop at the margin. The batch, the single call (hash map) and the
// definition agree. (Debug and sanitizer builds also assert every read is inside the copy.)
TEST(SaliencyGain, DenseCopyWalksAgreeForViewpointsInsideAndOutsideTheCopy) {
  VoxelGrid g(room_config());
  fill(g, {0, 0, 0}, {23, 39, 19}, VoxelState::kFree);               // blocks 0-2 along x
  fill(g, {24, 16, 6}, {24, 23, 13}, VoxelState::kOccupiedSalient);  // a poster at x = 4.9 m
  fill(g, {25, 8, 0}, {31, 31, 15}, VoxelState::kFree);  // free behind it, to block 3's face
  const GainConfig config = level_camera();
  const GainEvaluator eval(config);
  std::vector<State4> xi;
  for (double x = 5.1; x < 7.95; x += 0.1)
    for (const double y : {3.5, 4.0})
      xi.push_back({Vec3d(x, y, 2.0), std::numbers::pi});  // looking back at the poster
  std::vector<double> batch(xi.size());
  eval.saliency_gains(PreparedGrid(g), xi, batch);
  std::size_t seen = 0, beyond = 0;
  for (std::size_t i = 0; i < xi.size(); ++i) {
    const double sal = test::reference_saliency_gain(g, config, xi[i]);
    ASSERT_NEAR(batch[i], sal, kBatchRelTolerance * std::max(1.0, sal)) << i;
    ASSERT_NEAR(eval.saliency_gain(g, xi[i]), sal, kBatchRelTolerance * std::max(1.0, sal)) << i;
    const bool free_view = xi[i].position.x() < 6.4;  // else in the margin or beyond the copy
    EXPECT_EQ(sal > 0.0, free_view) << i;
    seen += sal > 0.0 ? 1 : 0;
    beyond += xi[i].position.x() > 6.6 ? 1 : 0;
  }
  EXPECT_GE(seen, 20u);
  EXPECT_GE(beyond, 20u);
}

// A map whose allocated blocks span a box too large for PreparedGrid's dense copy (two
// clusters 800 m apart): the batch calls fall back to the hash map with the same results.
TEST(GainEvaluator, HugeMapsFallBackToTheHashMapWithTheSameResults) {
  GridConfig c;
  c.resolution_m = kR;
  c.bounds = {Vec3d(0, 0, 0), Vec3d(800, 800, 4)};
  VoxelGrid g(c);
  fill(g, {0, 0, 0}, {29, 39, 19}, VoxelState::kFree);  // a free room (unknown would block)
  fill(g, {30, 0, 1}, {30, 39, 19}, VoxelState::kOccupiedSalient);         // a salient wall
  fill(g, {3990, 3990, 0}, {3999, 3999, 5}, VoxelState::kOccupiedNormal);  // far away
  const GainEvaluator eval(level_camera());
  const std::vector<State4> xi = {
      {Vec3d(2.1, 4.1, 2.1), 0.0}, {Vec3d(3.3, 2.5, 1.0), 0.4}, {Vec3d(4.0, 6.0, 3.0), -0.3}};
  std::vector<double> e(xi.size()), s(xi.size());
  eval.exploration_gains(g, xi, e);
  eval.saliency_gains(g, xi, s);
  double total_s = 0.0;
  for (std::size_t i = 0; i < xi.size(); ++i) {
    EXPECT_EQ(e[i], eval.exploration_gain(g, xi[i])) << i;
    EXPECT_EQ(s[i], eval.saliency_gain(g, xi[i])) << i;
    total_s += s[i];
  }
  EXPECT_GT(total_s, 0.0);
}

}  // namespace
}  // namespace vsep
