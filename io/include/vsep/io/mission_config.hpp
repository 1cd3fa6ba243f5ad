#pragma once
// Mission configuration files (YAML): the presets of data/configs/ (table1.yaml for the
// paper's experiments, sim.yaml for its simulation study) and user variants of them.
//
// A file lists only what it changes; everything else keeps the value of `base` (by default
// the library's defaults, which are Table I). Sections and keys:
//
//   mission:  endurance_s, frame_rate_hz, initial_turn, stall_hover_s, max_stalls
//   camera:   width, height, fx, fy, cx, cy (full-resolution pinhole camera), render_scale,
//             pitch_down_deg, fov_deg [vertical, horizontal], sensor_range_m (d_max^sensor),
//             planner_range_m (d_max^planner)
//   map:      resolution_m, margin_m, prob_hit, prob_miss, clamp_min, clamp_max,
//             occupied_threshold
//   saliency: gamma, threshold, ior_threshold, beta, ior_clock (saliency_frames | seconds:
//             the unit of beta, DESIGN.md), pixel_stride, min_pixel_value, sticky_labels,
//             processing_scale, min_peak_over_median, min_conspicuity, spill_radius_px,
//             spill_depth_ratio,
//             keep_top_fraction, source (model | scene_labels: the simulator supplies the
//             scene's ground truth as the saliency image, an ablation; sim::SaliencySource)
//   gains:    tau, weights [unmapped, occupied, free], exploration_kernel (scan | rays: the
//             exploration gain's visibility, GainConfig::exploration_kernel; both count the
//             same voxels up to the ray set's misses, scan is the default and faster)
//   planner:  velocity_m_s, yaw_rate_deg_s, collision_box_m [x, y, z],
//             exploration {n_min, n_max, edge_length_m, lambda, min_gain_voxels,
//                          goal_yaw_candidates},
//             saliency {n_max, n_hard_max, local_set_radius_m, min_edge_length_m,
//                       gain_sample_period_s, yaw_candidates,
//                       budget {mode: adaptive|fixed_ratio, nu, zeta_max, fixed_ratio}},
//             saliency_driven {start_explored_fraction, n_max, edge_length_m, yaw_candidates},
//             gaze {enabled, period_s, steps_per_period, min_exploration_ratio}
//
// One quantity has one key and one field of EngineConfig (vsep/engine/config.hpp), which
// derive() hands to every module that needs it: the camera's pitch, FoV and focal lengths
// feed the simulator, the gain kernels and eq. (11) alike; the map resolution feeds the grid
// and the gains; the sensor range feeds depth integration and saliency projection. Unknown or
// duplicate keys, wrong types and out-of-range values fail with ConfigFileError naming
// file:line:column and the key path; the result is then validated as a whole
// (validate(MissionConfig)).

#include <filesystem>
#include <stdexcept>
#include <string>
#include <vector>

#include "vsep/sim/mission.hpp"

namespace vsep::io {

class ConfigFileError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// Reads `file` over `base`. Throws ConfigFileError.
[[nodiscard]] MissionConfig load_mission_config(const std::filesystem::path& file,
                                                const MissionConfig& base = {});

/// A configuration document held in memory (e.g. the one a recorded bag carries), read as
/// load_mission_config reads a file; `source` names it in errors. Throws ConfigFileError.
[[nodiscard]] MissionConfig parse_mission_config(const std::string& text, const std::string& source,
                                                 const MissionConfig& base = {});

/// `files` in order over `base`, each read over the result of those before it (later files
/// override earlier ones: a preset and the deltas over it, as `--config` takes them), then
/// `sets` over that (apply_overrides). Throws ConfigFileError naming the file or the --set.
[[nodiscard]] MissionConfig load_mission_configs(const std::vector<std::string>& files,
                                                 const std::vector<std::string>& sets,
                                                 const MissionConfig& base = {});

/// `base` with `key.path=value` overrides (the command line's --set), e.g.
/// "planner.saliency.n_max=300", "camera.fov_deg=[60, 90]", "saliency.ior_clock=seconds":
/// keys and values as in a file, read together as one file over `base` with the same checks.
/// A key given twice is an error. Throws ConfigFileError naming the --set and the key path.
[[nodiscard]] MissionConfig apply_overrides(const MissionConfig& base,
                                            const std::vector<std::string>& sets);

/// The configuration as a complete YAML document in the format above (load_mission_config
/// reads it back to the same values); written next to results so a run can be repeated.
[[nodiscard]] std::string to_yaml(const MissionConfig& config);

}  // namespace vsep::io
