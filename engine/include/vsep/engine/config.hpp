#pragma once
// EngineConfig: the engine's one configuration. Every quantity is held once; derive() hands
// each module (perception, gain kernels, planner) its part and validates once, naming the
// EngineConfig field. So a camera pitch, a resolution or a sensor range cannot disagree
// between modules: there is only one of each. Defaults are the paper's Table I, and vsep's
// default algorithm where it goes beyond the paper (issue 22; the modules' own config structs
// keep the paper's definitions, and data/configs/paper_literal.yaml restores them here):
//   - saliency.model.min_conspicuity = kDefaultMinConspicuity: a kept pixel must stand out in
//     absolute terms, not only be among its frame's top 5 % (docs/kernels/saliency_labels.md);
//   - planner.gaze.enabled: VSEP's headings along the chosen path follow eq. (11) (gaze.hpp).
// The spill rule (saliency.spill_radius_px) stays off: with it on, five seeds gave the same
// views per frame at a lower label recall (docs/results/attention).
//
//   camera       intrinsics, FoV, pitch η^m, d_max^sensor, d_max^planner, frame scale
//   map          r, V^E, margin, memory cap, occupancy model          (GridConfig)
//   depth        min range, pixel stride of depth integration
//   saliency     the image model and the mapping: γ, S^thres, S^IOR, β, IOR clock, stride
//   scene        the Embree scene of the map                           (MapSceneConfig)
//   gains        exploration weights and kernel, τ of eq. (11)
//   planner      the three trees, time budget, collision box, motion   (PlannerConfig)
//
// Units: metres, radians, seconds; pixels for the intrinsics (full resolution).

#include <optional>

#include "vsep/engine/perception.hpp"
#include "vsep/engine/planner/planner_config.hpp"
#include "vsep/kernels/gains.hpp"

namespace vsep {

/// The absolute conspicuity floor of vsep's default (SaliencyConfig::min_conspicuity): raw
/// saliency on the [0,1] scale, for the model run on 320 x 180 frames (docs/kernels/
/// saliency_labels.md, where it was measured).
inline constexpr double kDefaultMinConspicuity = 0.012;
/// The saliency model of vsep's default: the released node's, with the conspicuity floor.
[[nodiscard]] SaliencyConfig default_saliency_model();

/// The planner of vsep's default: Table I's, with the gaze schedule.
[[nodiscard]] PlannerConfig default_planner();

/// Table I's camera at full resolution: 1280 x 720, f_x 704.58, f_y 705.71, principal point
/// at the image centre (pixel centres at integers: 639.5, 359.5).
[[nodiscard]] PinholeIntrinsics table_one_intrinsics();

/// The camera, once for every module: the simulator renders with it, depth integration and
/// saliency projection cut at sensor_range_m, the gain kernels use its FoV, pitch,
/// planner_range_m and focal lengths (eq. (11)).
struct CameraSpec {
  PinholeIntrinsics intrinsics = table_one_intrinsics();         // full resolution
  double fov_vertical_rad = CameraModel{}.fov_vertical_rad;      // a_v, the planner's frustum
  double fov_horizontal_rad = CameraModel{}.fov_horizontal_rad;  // a_h
  double pitch_down_rad = CameraModel{}.pitch_down_rad;          // η^m, positive looks down
  double sensor_range_m = 5.0;                                   // d_max^sensor
  double planner_range_m = CameraModel{}.max_range_m;            // d_max^planner
  /// Resolution of the frames given to integrate() over `intrinsics`' (the simulator renders
  /// at a quarter): sets the saliency model's processing size and the projection's stride.
  double frame_scale = 0.25;
};

/// Depth integration (the range is camera.sensor_range_m).
struct DepthSpec {
  double min_range_m = IntegrationConfig{}.min_range_m;  // closer returns are skipped
  int pixel_stride = IntegrationConfig{}.pixel_stride;   // every n-th pixel in u and v
};

/// The attention model and the saliency mapping (eq. (6)-(8); the range is the sensor's).
struct SaliencySpec {
  /// The image model; its processing_scale is relative to the camera's full resolution.
  SaliencyConfig model = default_saliency_model();
  float gamma = SaliencyMappingConfig{}.gamma;                       // γ of eq. (7)
  float threshold = SaliencyMappingConfig{}.s_thres;                 // S^thres (0-255)
  float ior_threshold = SaliencyMappingConfig{}.s_ior;               // S^IOR (0-255)
  double beta = SaliencyMappingConfig{}.beta;                        // β, per IOR clock unit
  IorClockUnit ior_clock = SaliencyMappingConfig{}.clock_unit;       // β's unit (DESIGN.md)
  int pixel_stride = SaliencyMappingConfig{}.full_res_pixel_stride;  // full-resolution pixels
  float min_pixel_value = SaliencyMappingConfig{}.min_pixel_value;   // projected pixels (0: all)
  bool sticky_labels = SaliencyMappingConfig{}.sticky_salient;       // salient until inhibited
  double spill_radius_px = SaliencyMappingConfig{}.spill_radius_px;  // full-res px (0: off)
  double spill_depth_ratio = SaliencyMappingConfig{}.spill_depth_ratio;  // >= 1
};

/// The gain kernels' own parameters (camera and resolution come from camera and map).
struct GainSpec {
  ExplorationWeights weights;  // NBVP's igUnmapped, igOccupied, igFree
  ExplorationKernel exploration_kernel = ExplorationKernel::kShadowScan;
  double tau = GainConfig{}.tau;  // τ, eq. (11)
};

struct EngineConfig {
  CameraSpec camera;
  GridConfig map;
  DepthSpec depth;
  SaliencySpec saliency;
  MapSceneConfig scene;
  GainSpec gains;
  PlannerConfig planner = default_planner();
  int threads = 0;  // per entry point (integrate, plan); 0: one per hardware thread
  /// Mission start on the stamps' clock; unset: the stamp of the first frame integrated (or
  /// of the first plan request, whichever comes first).
  std::optional<double> mission_start_s;
};

/// What each module is constructed with.
struct ModuleConfigs {
  PerceptionConfig perception;
  GainConfig gains;
  PlannerConfig planner;
};

/// The modules' configurations, validated. Throws std::invalid_argument whose message
/// starts with the EngineConfig field, e.g. "EngineConfig.camera.fov_vertical_rad: ...".
[[nodiscard]] ModuleConfigs derive(const EngineConfig& config);

/// derive()'s checks alone. Throws std::invalid_argument naming the field.
void validate(const EngineConfig& config);

/// The same checks without map.bounds, for a configuration whose bounds come later (a
/// config file: the scene or the recording supplies V^E).
void validate_parameters(const EngineConfig& config);

/// The planner's camera: FoV, pitch and d_max^planner (what the gain kernels and the
/// metrics' view counts use).
[[nodiscard]] CameraModel planner_camera(const CameraSpec& camera);

}  // namespace vsep
