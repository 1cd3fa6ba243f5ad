#pragma once
// Evaluation of a simulated mission against the true world (paper §V, Fig. 4 and 7).
//
// Ground-truth salient voxels: the voxels at map resolution that hold points of the surfaces
// of scene objects marked salient (the planner never sees this flag).
//
// N_V(m): the number of camera frames in which voxel m is inside the frustum (FoV, mounting
// pitch, d_max^planner), and unoccluded in the true world: the segment from the camera to
// m's centre meets no surface before m's own (a surface within half a voxel diagonal of the
// centre). nv_mean is its mean over the ground-truth salient voxels; nv_per_frame_pct =
// nv_mean / camera frames · 100. The same is reported over the voxels the map itself
// labelled salient (or inhibited) by the end of the mission.
//
// Reachable volume: the voxels of V^E whose centre can be reached from the start through
// free space (6-neighbour steps that cross no surface). Object interiors and sealed pockets
// are not reachable; explored_reachable is the known fraction of the reachable voxels.
//
// Everything is recomputed from the frame records (camera poses), so the counts can be
// checked by recounting a stored trajectory.

#include <functional>
#include <optional>
#include <span>
#include <vector>

#include "vsep/kernels/frustum.hpp"
#include "vsep/sim/mission.hpp"

namespace vsep {

/// Keys of the ground-truth salient voxels at resolution r, ascending.
[[nodiscard]] std::vector<VoxelKey> ground_truth_salient_voxels(const sim::World& world,
                                                                double resolution_m);

/// N_V for each voxel, from the camera states of the frames (in parallel over voxels).
[[nodiscard]] std::vector<uint32_t> count_views(const sim::World& world,
                                                std::span<const VoxelKey> voxels,
                                                double resolution_m,
                                                std::span<const State4> frame_states,
                                                const CameraModel& camera);

/// Voxels of V^E reachable from `start` through free space, ascending.
[[nodiscard]] std::vector<VoxelKey> reachable_voxels(const sim::World& world, const VoxelGrid& grid,
                                                     const Vec3d& start);

/// What an estimate cost: lattice views in all, views scanned, rounds (kFrontier).
struct ObservableStats {
  std::size_t views = 0;
  std::size_t views_scanned = 0;
  int rounds = 0;
};

/// The complement of the paper's residual volume (Definition 1): voxels of V^E that some
/// collision-free configuration connected to the start can perceive. Estimated by scanning
/// from a lattice of such configurations (`spacing_m` apart, 8 yaws each) with the mission's
/// camera at a reduced resolution and marking what the depth integration would mark: the
/// estimate is the union of the voxels the scans of all lattice views know.
///
/// kFrontier (the default) computes that union, or a subset missing a few voxels, without
/// scanning every view (docs/kernels/observable_volume.md: the proof, and where the subset can
/// fall short; on the six scenes 3 voxels of 11747 in one case): it scans a coarse subset,
/// then, in rounds, only the views whose frustum (range and field of view, grown by a voxel's
/// half-diagonal) holds a frontier voxel of the union so far: an unknown voxel whose cube
/// meets V^E, lies not wholly inside a solid, and has a known 26-neighbour. A view that holds
/// none cannot add a voxel: the first unknown voxel along any of its rays would be one. It
/// stops when no view is left to scan. kExhaustive scans every view (the reference).
/// Both are deterministic and independent of the thread count. Throws std::invalid_argument
/// for yaws outside [1, 8] or a non-positive spacing or scale, std::runtime_error if a scan is
/// rejected (e.g. the grid's memory cap).
struct ObservableConfig {
  enum class Method { kFrontier, kExhaustive };
  double spacing_m = 0.5;
  int yaws = 8;
  double render_scale = 0.1;
  Method method = Method::kFrontier;
  double coarse_spacing_m = 2.0;  // kFrontier's first round: positions this far apart
  int views_per_block = 4;        // kFrontier: views a frontier block nominates per round
  /// Called on the calling thread after each round with the cost so far (may be empty).
  std::function<void(const ObservableStats&)> progress;
};
[[nodiscard]] std::vector<VoxelKey> observable_voxels(const sim::World& world,
                                                      const MissionConfig& mission,
                                                      const ObservableConfig& config = {},
                                                      ObservableStats* stats = nullptr);

/// How well the map's saliency labels match the scene's ground truth. "Ever labelled": a
/// voxel of the final map that is labelled salient or inhibited, or was salient and is normal
/// again (its salient_since is set); what stopped being occupied keeps its label here.
///   precision   = labelled voxels within one voxel (26-neighbourhood) of a ground-truth
///                 salient voxel / labelled voxels
///   recall      = ground-truth salient voxels that are labelled (the same key) / all of them
///   recall_seen = the same over the ground-truth voxels some camera frame saw (N_V > 0): the
///                 back faces of an object against a wall are in the first denominator only
struct LabelQuality {
  std::size_t labelled = 0;
  std::size_t labelled_on_salient = 0;
  std::size_t gt_labelled = 0;
  std::size_t gt_seen_labelled = 0;
  double precision = 0.0;
  double recall = 0.0;
  double recall_seen = 0.0;
};
/// `gt_keys` ascending (ground_truth_salient_voxels), `nv` their N_V (or empty).
[[nodiscard]] LabelQuality label_quality(const VoxelGrid& map, std::span<const VoxelKey> gt_keys,
                                         std::span<const uint32_t> nv);

struct PlanningStats {
  double mean_ms = 0.0, p95_ms = 0.0, max_ms = 0.0;
};

struct MissionMetrics {
  double nv_mean = 0.0;           // over ground-truth salient voxels
  double nv_per_frame_pct = 0.0;  // nv_mean / camera_frames · 100
  double nv_mean_map_salient = 0.0;
  double nv_per_frame_pct_map_salient = 0.0;
  // nv_per_frame_pct over the frames of each phase: those up to exploration_phase_s (the
  // whole mission in NBVP mode) and those after (VSEP's saliency-driven phase; none without
  // a frame in it).
  std::size_t exploration_phase_frames = 0;
  double nv_per_frame_pct_exploration_phase = 0.0;
  std::optional<double> nv_per_frame_pct_saliency_driven_phase;
  std::size_t gt_salient_voxels = 0;
  std::size_t gt_salient_voxels_seen = 0;  // N_V > 0
  std::size_t map_salient_voxels = 0;      // labelled salient or inhibited at the end
  LabelQuality labels;
  std::size_t camera_frames = 0;
  double mission_time_s = 0.0;
  double explored_fraction = 0.0;    // ε over V^E
  double explored_reachable = 0.0;   // known fraction of the reachable voxels
  double explored_observable = 0.0;  // known fraction of the observable voxels (V^E \ V_res)
  double path_length_m = 0.0;
  PlanningStats planning_ms;
  std::size_t iterations = 0;
  double exploration_phase_s = 0.0;
  double saliency_driven_phase_s = 0.0;
  double sim_over_wall = 0.0;  // simulated seconds per wall-clock second
  std::vector<uint32_t> nv;    // per ground-truth salient voxel, same order as gt keys
  std::vector<VoxelKey> gt_keys;
};

/// `observable`: observable_voxels() of the scene (ascending; computed once per scene and
/// mission config by the caller, as it is the slowest part).
[[nodiscard]] MissionMetrics compute_metrics(const sim::World& world, const MissionResult& mission,
                                             const CameraModel& camera,
                                             std::span<const VoxelKey> observable);

}  // namespace vsep
