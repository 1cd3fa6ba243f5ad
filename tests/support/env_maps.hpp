#pragma once
// Fixed maps of the paper's environments (data/maps/{arena,machine_shop}_half.vsepmap): a
// short deterministic simulated flight through the scene (data/scenes/*.yaml) with the
// simulator's RGB-D camera and the perception pipeline (saliency, depth integration, saliency
// projection, IOR), stopped when about half of V^E is known. gen_env_maps writes them with
// their golden gains and the planner's stored first path (data/README.md).

#include <filesystem>
#include <string>
#include <vector>

#include "vsep/engine/perception.hpp"
#include "vsep/engine/planner/planner_config.hpp"
#include "vsep/kernels/voxel_grid.hpp"

namespace vsep::test {

enum class EnvMap { kArenaHalf, kMachineShopHalf };
inline constexpr EnvMap kEnvMaps[] = {EnvMap::kArenaHalf, EnvMap::kMachineShopHalf};

/// "arena_half", "machine_shop_half".
[[nodiscard]] std::string env_map_name(EnvMap m);
/// data/scenes/<scene>.yaml of the map.
[[nodiscard]] std::filesystem::path env_scene_path(EnvMap m);
/// data/maps/<name>.vsepmap.
[[nodiscard]] std::filesystem::path env_map_path(EnvMap m);

/// The flight: the scene's start, then these waypoints (the robot flies straight lines at
/// the default limits and takes frames at 4 Hz).
[[nodiscard]] std::vector<State4> env_flight(EnvMap m);
/// Where the flight ends: the robot's state when the map was frozen (the planner regression
/// and BM_PlanIteration plan from here).
[[nodiscard]] State4 env_flight_end(EnvMap m);

/// Perception configuration of the flight: defaults, r = 0.2 m, V^E = the scene's bounds.
[[nodiscard]] PerceptionConfig env_perception_config(const Aabb& bounds);

/// Flies the flight and returns the map (takes a few seconds; deterministic on one machine,
/// but the rendered and saliency images may differ in the last bits across libraries, so
/// the stored files, not this function, are the frozen inputs).
/// `frames`, when given, receives the number of frames and `duration_s` the flight's length.
[[nodiscard]] VoxelGrid build_env_map(EnvMap m, std::size_t* frames = nullptr,
                                      double* duration_s = nullptr);

/// Planner configuration of the planner regression test and BM_PlanIteration: Table I
/// defaults with a fixed seed; `mode` VSEP or NBVP, `gaze` the heading schedule (VSEP only).
[[nodiscard]] PlannerConfig env_planner_config(PlannerMode mode, bool gaze = false);
/// Mission time passed to plan(): the flights take about 82 s (arena: 24 s of turning on the
/// spot, 3.2 m and 2.6 m at v_t = 0.125 m/s, three quarter turns) and 76 s (machine shop).
inline constexpr double kEnvMissionTimeS = 80.0;

/// First paths of the planner regression: data/maps/<name>.plan_<mode>.csv (mode vsep,
/// vsep_gaze or nbvp), one waypoint (x, y, z, yaw) per line.
[[nodiscard]] std::filesystem::path env_plan_path(EnvMap m, PlannerMode mode, bool gaze = false);
void save_path_csv(const std::filesystem::path& path, const std::vector<State4>& waypoints);
[[nodiscard]] std::vector<State4> load_path_csv(const std::filesystem::path& path);

}  // namespace vsep::test
