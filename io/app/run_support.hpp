#pragma once
// Shared by `vsep run` and `vsep compare`: the metrics summary on stdout and the pictures of
// one mission.

#include <filesystem>
#include <nlohmann/json.hpp>
#include <span>
#include <string>
#include <vector>

#include "vsep/sim/metrics.hpp"
#include "vsep/sim/mission.hpp"

namespace vsep::cli {

void print_metrics(const MissionMetrics& m, std::size_t observable_voxels);

/// The strings separated by ", " (e.g. the --config files, for messages and summaries).
[[nodiscard]] std::string join(const std::vector<std::string>& parts);

/// Writes into `dir`: map_top.png (the final map from above, voxel colours of the paper's
/// Fig. 6 — salient orange, inhibited green, normal blue, shaded by height; known free space
/// light grey, unknown dark — with the flown path, start and planning iterations), map.png
/// (an oblique 3D render of the occupied voxels in the same colours with the path, start red,
/// end black), map.ply (coloured voxel cubes for MeshLab / CloudCompare), and
/// saliency_NNNN.png for the saliency images the mission kept. Returns the paths written.
std::vector<std::filesystem::path> write_mission_pictures(const std::filesystem::path& dir,
                                                          const sim::World& world,
                                                          const MissionConfig& config,
                                                          const MissionResult& result);

/// One mission of `vsep run` or `vsep compare`: fly it, evaluate it, write everything into
/// `out` (metrics.json, trajectory.csv, iterations.csv, config.yaml, map.vsepmap, pictures).
/// The directory is complete or absent: the outputs are written into
/// `<out>.vsep-partial-<host>-<pid>`, which then replaces `out` as a whole. An existing `out`
/// must hold only a mission's outputs (an earlier run's); anything else, and the working
/// directory or a parent of it, is refused before the mission flies.
struct RunSpec {
  const sim::World* world = nullptr;
  std::string scene_name, scene_file;
  MissionConfig config;  // planner mode, seed and endurance already set
  std::string planner;   // "vsep" / "nbvp", for the record
  std::filesystem::path out;
  int saliency_frames = 4;  // saliency images to keep and write
  bool progress = false;    // a live progress line on stderr
};
struct RunOutcome {
  MissionMetrics metrics;
  nlohmann::json json;  // what metrics.json holds
  std::vector<std::filesystem::path> written;
  double mission_wall_s = 0.0;
};
/// `observable`: observable_voxels() of the scene for this config.
[[nodiscard]] RunOutcome run_and_write(const RunSpec& spec, std::span<const VoxelKey> observable);

/// The paired protocol of `vsep compare` (the paper's 300 s versus 400 s): VSEP's endurance is
/// `ratio` x the mission time (s) of the NBVP mission in `nbvp_run_dir` (its metrics.json), the
/// same scene and seed. Throws, naming the directory, when that mission has no metrics.json.
[[nodiscard]] double paired_endurance_s(const std::filesystem::path& nbvp_run_dir, double ratio);

}  // namespace vsep::cli
