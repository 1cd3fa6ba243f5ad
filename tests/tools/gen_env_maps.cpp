// gen_env_maps: writes the fixed maps of the paper's environments and their goldens.
//
//   build/tests/gen_env_maps [OUT_DIR]      (default: <source>/data/maps)
//   build/tests/gen_env_maps --plans-only   the plans alone, from the stored maps (after a
//                                           change to the planner only)
//   build/tests/gen_env_maps --gains-only   the gain goldens and the plans, from the stored
//                                           maps (after a change to the gain kernels)
//
// For the half-explored arena and machine shop (support/env_maps.hpp): <name>.vsepmap from a
// short simulated flight through the perception pipeline, and <name>.gains.csv with 16 free
// viewpoints and the gains GainEvaluator computes there (Table I, r = 0.2 m), and
// <name>.plan_{vsep,nbvp}.csv, the planner's first path from the flight's end (seed and
// config in env_maps.hpp) for tests/test_planner_regression.cpp. Rerun it (and
// commit the result) only when a change to the maps or the gains is intended.

#include <tbb/task_arena.h>

#include <filesystem>
#include <iostream>
#include <string>
#include <utility>

#include "support/env_maps.hpp"
#include "support/gain_maps.hpp"
#include "support/test_paths.hpp"
#include "vsep/engine/kernel_gain_source.hpp"
#include "vsep/engine/planner/planner.hpp"
#include "vsep/io/map_file.hpp"
#include "vsep/kernels/gains.hpp"

namespace {

constexpr std::size_t kGoldenViewpoints = 16;
constexpr uint64_t kGoldenSeed = 20180521;  // ICRA 2018, as gen_gain_maps

/// The map of a short simulated flight.
void write_map(vsep::test::EnvMap m, const std::filesystem::path& map_path) {
  using namespace vsep;
  std::size_t frames = 0;
  double duration_s = 0.0;
  io::save_map(test::build_env_map(m, &frames, &duration_s), map_path);
  std::cout << map_path.string() << ": " << std::filesystem::file_size(map_path) << " bytes, "
            << frames << " frames, last at " << duration_s << " s\n";
}

/// The gains at the golden viewpoints of the stored map.
void write_gains(const std::filesystem::path& map_path) {
  using namespace vsep;
  const VoxelGrid grid = io::load_map(map_path);  // goldens of exactly what is stored
  const GainEvaluator evaluator(test::table_i_gain_config(grid.resolution()));
  const std::vector<test::GoldenGain> rows =
      test::golden_gains(grid, evaluator, kGoldenViewpoints, kGoldenSeed);
  std::filesystem::path golden = map_path;
  golden.replace_extension(".gains.csv");
  test::save_golden(golden, rows);
  std::cout << map_path.string() << ": " << grid.num_blocks() << " blocks, explored "
            << 100.0 * grid.explored_fraction() << " %, " << grid.salient_voxels().size()
            << " salient voxels\n"
            << golden.string() << ": " << rows.size() << " viewpoints\n";
}

}  // namespace

int main(int argc, char** argv) {
  using namespace vsep;
  const std::string mode_arg = argc > 1 ? argv[1] : "";
  const bool plans_only = mode_arg == "--plans-only", gains_only = mode_arg == "--gains-only";
  if (!plans_only && !gains_only && mode_arg.starts_with("--")) {
    std::cerr << "gen_env_maps: unknown option " << mode_arg
              << " (usage: gen_env_maps [OUT_DIR | --plans-only | --gains-only])\n";
    return 2;
  }
  const std::filesystem::path out = argc > 1 && !plans_only && !gains_only
                                        ? std::filesystem::path(argv[1])
                                        : test::data_path("maps");
  std::filesystem::create_directories(out);
  for (const test::EnvMap m : test::kEnvMaps) {
    const std::filesystem::path map_path = out / (test::env_map_name(m) + ".vsepmap");
    if (!plans_only && !gains_only) write_map(m, map_path);
    if (!plans_only) write_gains(map_path);
    const VoxelGrid grid = io::load_map(map_path);  // plans from exactly what is stored
    const GainEvaluator evaluator(test::table_i_gain_config(grid.resolution()));
    // The planner regression's first paths: one iteration from the flight's end.
    const KernelGainSource gains(evaluator, grid);
    for (const auto& [mode, gaze] :
         {std::pair{PlannerMode::kVsep, false}, std::pair{PlannerMode::kVsep, true},
          std::pair{PlannerMode::kNbvp, false}}) {
      Planner planner(test::env_planner_config(mode, gaze));
      const PlanResult r = tbb::task_arena(1).execute([&] {
        return planner.plan(grid, gains, test::env_flight_end(m), test::kEnvMissionTimeS,
                            no_deadline());
      });
      if (r.status != PlanStatus::kPathFound) {
        std::cerr << test::env_map_name(m) << ": plan failed: " << to_string(r.status) << " "
                  << r.message << "\n";
        return 1;
      }
      const std::filesystem::path plan_path = out / test::env_plan_path(m, mode, gaze).filename();
      test::save_path_csv(plan_path, r.path);
      std::cout << plan_path.string() << ": " << r.path.size() << " waypoints, "
                << r.exploration_tree.size() << " nodes in T^E, " << r.timings.total_ms << " ms\n";
    }
  }
  return 0;
}
