#pragma once
// What `vsep run` writes for one mission, and reading it back (for `vsep compare`, tests and
// users' scripts).
//
//   metrics.json     the metrics (names as in DESIGN.md: nv_mean, nv_per_frame_pct,
//                    camera_frames, mission_time_s, explored_fraction, path_length_m,
//                    planning_ms {mean, p95, max}, ...), the run's identity (scene, planner,
//                    seed), the explored fraction over time and sim_over_wall
//   trajectory.csv   one row per camera frame: stamp, robot state, camera pose T_W_C
//                    (translation + quaternion w x y z), explored fraction, salient voxels,
//                    frame status — everything the N_V recount needs
//   iterations.csv   one row per planning iteration: stamp, state, status, phase, gains,
//                    time budget, planning times, path length
//   paths.csv        the path of every iteration that returned one, one row per waypoint:
//                    plan (the iteration), waypoint, x_m, y_m, z_m, yaw_rad. The robot
//                    flies each path whole along straight segments, except the last, which
//                    the endurance may cut short: the flown path is these polylines or less
//                    (`vsep scene SCENE --check-path paths.csv` checks them)
//   config.yaml      the effective configuration (io/mission_config.hpp format)
//
// Files are written to a temporary name and renamed, so a reader never sees a torn file.
// Readers throw ReportFileError naming the file, line and field.

#include <filesystem>
#include <nlohmann/json_fwd.hpp>
#include <stdexcept>
#include <string>
#include <vector>

#include "vsep/sim/metrics.hpp"
#include "vsep/sim/mission.hpp"

namespace vsep::io {

class ReportFileError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

struct RunIdentity {
  std::string scene;       // scene name
  std::string scene_file;  // as given
  std::string planner;     // "vsep" or "nbvp"
  uint64_t seed = 0;
};

[[nodiscard]] nlohmann::json metrics_to_json(const RunIdentity& id, const MissionResult& mission,
                                             const MissionMetrics& metrics);

/// Writes metrics.json, trajectory.csv, iterations.csv, paths.csv and config.yaml into `dir`
/// (created if needed). Returns the paths written.
std::vector<std::filesystem::path> write_mission_report(const std::filesystem::path& dir,
                                                        const RunIdentity& id,
                                                        const MissionConfig& config,
                                                        const MissionResult& mission,
                                                        const MissionMetrics& metrics);

/// Writes `text` to `path` through a temporary file and a rename.
void write_text_atomic(const std::filesystem::path& path, const std::string& text);

[[nodiscard]] nlohmann::json read_json(const std::filesystem::path& path);

/// One row of trajectory.csv.
struct TrajectoryRow {
  std::size_t frame = 0;
  double stamp_s = 0.0;
  State4 state;
  Pose T_W_C = Pose::Identity();
  double explored_fraction = 0.0;
  std::size_t salient_voxels = 0;
  int status = 0;
};
[[nodiscard]] std::vector<TrajectoryRow> read_trajectory_csv(const std::filesystem::path& path);

}  // namespace vsep::io
