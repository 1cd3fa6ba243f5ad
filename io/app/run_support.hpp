#pragma once
// Shared by `vsep run` and `vsep compare`: the metrics summary on stdout and the pictures of
// one mission.

#include <filesystem>
#include <functional>
#include <nlohmann/json.hpp>
#include <opencv2/core/mat.hpp>
#include <optional>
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

/// What write_map_pictures draws: the map, the path flown (or the camera's, for a replay),
/// the planning iterations, the start, planned paths (`vsep replay --plan-at`, magenta), and
/// the saliency images with their frame index.
struct MapPictures {
  const VoxelGrid* map = nullptr;
  std::vector<Vec3d> path;
  std::vector<Vec3d> iterations;
  std::optional<Vec3d> start;
  std::vector<std::vector<Vec3d>> plans;
  std::vector<cv::Mat> saliency_images;
  std::vector<std::size_t> saliency_frame_index;
};
/// map_top.png, map.png, map.ply and saliency_NNNN.png as write_mission_pictures describes.
std::vector<std::filesystem::path> write_map_pictures(const std::filesystem::path& dir,
                                                      const MapPictures& pictures);
/// Whether `name` is a file write_map_pictures writes (for StagedDirectory's is_output).
[[nodiscard]] bool map_pictures_output(const std::string& name);

/// An output directory that is complete or absent: files are written into
/// `<out>.vsep-partial-<host>-<pid>` (staging()), which publish() then puts in the place of
/// `out` as a whole. An existing `out` may be replaced only if every file in it passes
/// `is_output` (an earlier run's); anything else, and the working directory or a parent of
/// it, is refused by the constructor (before the work) and again by publish(). Work that
/// fails (an exception before publish()) leaves neither a staging directory nor a change.
class StagedDirectory {
 public:
  /// `what` names the outputs in the refusal ("a mission's output", "a replay's output").
  StagedDirectory(const std::filesystem::path& out,
                  std::function<bool(const std::string& name)> is_output, std::string what);
  /// Removes the staging directory unless it was published (the work failed: nothing stays).
  ~StagedDirectory();
  StagedDirectory(const StagedDirectory&) = delete;
  StagedDirectory& operator=(const StagedDirectory&) = delete;
  /// The staging directory, created on the first call (so that a run killed before it writes
  /// leaves nothing).
  [[nodiscard]] const std::filesystem::path& staging();
  [[nodiscard]] const std::filesystem::path& final_dir() const { return final_; }
  /// Moves the staging directory into place; returns `paths` (in staging) as they are now.
  /// When the move fails, the previous `out` is put back and the error propagates.
  std::vector<std::filesystem::path> publish(const std::vector<std::filesystem::path>& paths);

 private:
  std::filesystem::path final_, staging_;
  std::function<bool(const std::string&)> is_output_;
  std::string what_, tag_;
  bool created_ = false, published_ = false;
};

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
  int saliency_frames = 4;   // saliency images to keep and write
  bool progress = false;     // a live progress line on stderr
  MissionObserver observer;  // e.g. a bag recorder (vsep run --record-bag)
};
struct RunOutcome {
  MissionMetrics metrics;
  nlohmann::json json;  // what metrics.json holds
  std::vector<std::filesystem::path> written;
  double mission_wall_s = 0.0;
};
/// `observable`: observable_voxels() of the scene for this config.
[[nodiscard]] RunOutcome run_and_write(const RunSpec& spec, std::span<const VoxelKey> observable);
/// The same with the estimate made after the mission has flown (`estimate` is called once,
/// on this thread, before the metrics): the robot starts at once, and the estimate does not
/// share the cores with the mission's planning, whose wall-clock times the metrics report.
/// `observable_size` (if not null) receives the estimate's size.
[[nodiscard]] RunOutcome run_and_write(const RunSpec& spec,
                                       const std::function<std::vector<VoxelKey>()>& estimate,
                                       std::size_t* observable_size = nullptr);

/// observable_voxels(world, config), kept in `cache_dir` unless it is empty: the file
/// observable-<key>.bin there, <key> a 128-bit hash of the world's geometry (bounds, start,
/// every part's kind, pose, size and mesh), of the configuration (io::to_yaml with the
/// endurance at its default: more than the estimate reads, so other saliency or planner
/// settings miss the cache, but a mission's endurance does not), of the estimate's own
/// settings and the renderer's depth range, and of a version of the estimator. A
/// missing file is computed and written (atomically, so concurrent runs may share a cache); a
/// malformed one is computed again and replaced, with a warning on stderr.
/// `progress` (may be empty) is called after each round of the estimate.
[[nodiscard]] std::vector<VoxelKey> observable_voxels_cached(
    const sim::World& world, const MissionConfig& config, const std::filesystem::path& cache_dir,
    const std::function<void(const ObservableStats&)>& progress = {});

/// The paired protocol of `vsep compare` (the paper's 300 s versus 400 s): VSEP's endurance is
/// `ratio` x the mission time (s) of the NBVP mission in `nbvp_run_dir` (its metrics.json), the
/// same scene and seed. Throws, naming the directory, when that mission has no metrics.json.
[[nodiscard]] double paired_endurance_s(const std::filesystem::path& nbvp_run_dir, double ratio);

}  // namespace vsep::cli
