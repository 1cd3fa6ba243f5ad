// Planner regression on the fixed maps of the paper's environments (issue 7): a stored map
// and seed give the stored first path (data/maps/<map>.plan_{vsep,nbvp}.csv, written by
// gen_env_maps). The planner, the gain kernels and collision checking all feed the path, so a
// change in any of them that alters the planner's decision fails here; regenerate with
// build/tests/gen_env_maps (data/README.md) only when the change is intended. The iteration
// is also run on 1 and 2 threads and compared bit-for-bit.

#include <gtest/gtest.h>
#include <tbb/task_arena.h>

#include <cstdio>

#include "support/env_maps.hpp"
#include "support/gain_maps.hpp"
#include "vsep/engine/kernel_gain_source.hpp"
#include "vsep/engine/planner/planner.hpp"
#include "vsep/io/map_file.hpp"

namespace vsep {
namespace {

/// The stored waypoints are printed with 17 digits, so on the machine that wrote them the
/// path matches exactly; the tolerance only absorbs libm differences across platforms in
/// the last bits (a change of decision moves waypoints by decimetres).
constexpr double kPathToleranceM = 1e-9;
constexpr double kYawToleranceRad = 1e-9;

struct Case {
  test::EnvMap map;
  PlannerMode mode;
  bool gaze = false;  // the heading schedule along the path (planner.gaze, gaze.hpp)
};

class PlannerRegression : public ::testing::TestWithParam<Case> {};

TEST_P(PlannerRegression, StoredMapAndSeedGiveTheStoredFirstPath) {
  const auto [map, mode, gaze] = GetParam();
  const VoxelGrid grid = io::load_map(test::env_map_path(map));
  const GainEvaluator eval(test::table_i_gain_config(grid.resolution()));
  const KernelGainSource gains(eval, grid);
  auto run = [&](int threads) {
    Planner planner(test::env_planner_config(mode, gaze));
    tbb::task_arena arena(threads);
    return arena.execute([&] {
      return planner.plan(grid, gains, test::env_flight_end(map), test::kEnvMissionTimeS,
                          no_deadline());
    });
  };
  const PlanResult one = run(1), two = run(2);
  ASSERT_EQ(one.status, PlanStatus::kPathFound) << one.message;
  ASSERT_TRUE(one.has_path());
  ASSERT_EQ(one.path.size(), two.path.size());
  for (std::size_t i = 0; i < one.path.size(); ++i) {
    EXPECT_EQ(one.path[i].position, two.path[i].position) << "waypoint " << i;
    EXPECT_EQ(one.path[i].yaw_rad, two.path[i].yaw_rad) << "waypoint " << i;
  }
  const std::vector<State4> stored = test::load_path_csv(test::env_plan_path(map, mode, gaze));
  ASSERT_EQ(one.path.size(), stored.size());
  double worst_m = 0.0;
  for (std::size_t i = 0; i < stored.size(); ++i) {
    const double e = (one.path[i].position - stored[i].position).norm();
    worst_m = std::max(worst_m, e);
    EXPECT_LE(e, kPathToleranceM) << "waypoint " << i;
    EXPECT_NEAR(one.path[i].yaw_rad, stored[i].yaw_rad, kYawToleranceRad) << "waypoint " << i;
  }
  std::printf(
      "%s %s: %zu waypoints, worst deviation %.3g m; exploration gain %.4f m3, "
      "saliency gain %.4f (straight %.4f), %d admissible branches\n",
      test::env_map_name(map).c_str(),
      mode == PlannerMode::kVsep ? (gaze ? "vsep+gaze" : "vsep") : "nbvp", stored.size(), worst_m,
      one.exploration_gain, one.saliency_gain, one.straight_saliency_gain, one.admissible_branches);
}

INSTANTIATE_TEST_SUITE_P(
    Maps, PlannerRegression,
    ::testing::Values(Case{test::EnvMap::kArenaHalf, PlannerMode::kVsep},
                      Case{test::EnvMap::kArenaHalf, PlannerMode::kVsep, true},
                      Case{test::EnvMap::kArenaHalf, PlannerMode::kNbvp},
                      Case{test::EnvMap::kMachineShopHalf, PlannerMode::kVsep},
                      Case{test::EnvMap::kMachineShopHalf, PlannerMode::kVsep, true},
                      Case{test::EnvMap::kMachineShopHalf, PlannerMode::kNbvp}),
    [](const auto& param_info) {
      const Case& c = param_info.param;
      return test::env_map_name(c.map) +
             (c.mode == PlannerMode::kVsep ? (c.gaze ? "_vsep_gaze" : "_vsep") : "_nbvp");
    });

}  // namespace
}  // namespace vsep
