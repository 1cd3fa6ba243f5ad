#pragma once
// The per-frame perception pipeline (DESIGN.md "Data flow", steps 1–5):
//
//   1. saliency image S_ℓ = saliency(RGB)                      paper §IV-A.1
//   2. depth → occupancy update of the grid (DDA)                depth_integration.hpp
//   3. the Embree scene of occupied voxels, changed blocks only  map_scene.hpp
//   4. saliency projection onto the hit voxels                   eq. (6)–(7)
//   5. inhibition of return and voxel labels                     eq. (8), DESIGN.md
//
// Each step is timed. A frame is validated before anything is touched: a frame with a
// non-finite or non-rigid pose, a stamp that is not finite or not later than the previous
// frame's, images of the wrong type or size, or invalid intrinsics is rejected with a status
// and changes nothing (map, scene, clock, last saliency image). A frame the grid cannot hold
// (memory cap) is also rejected unchanged.
//
// Resolution: every frame is taken to be rendered at `render_scale` times the camera's full
// resolution (the pipeline cannot tell from the frame); that scale sets the saliency model's
// processing size (model_config) and the projection's pixel stride (saliency_projection.hpp).
// Every accepted frame is one saliency frame of the IOR clock.
//
// Threading: one thread at a time (integrate() mutates the map); the steps use TBB inside,
// and step 1 runs as a TBB task beside steps 2-3 (it touches no map state), so run
// integrate() inside a tbb::task_arena to bound the threads. Each step's time is the wall
// time from its start to its end, so saliency_ms overlaps integration_ms + scene_ms (and a
// thread waiting inside one may run work of the other). Results are bit-identical for any
// thread count. Lifetime: owns the grid, the scene and the model.
//
// Failures after the depth was applied (an exception from the scene update, the projection
// or inhibition, e.g. out of memory, or a failed saliency model) do not throw: the frame
// reports kInternalError with map_changed set, and the message names the step. If the scene
// update failed, the scene no longer matches the grid; the frame's projection is skipped and
// the next accepted frame rebuilds the whole scene (scene_current() says whether it
// matches). Only a failure before anything changed propagates as an exception.

#include <functional>
#include <memory>
#include <string>
#include <string_view>
#include <utility>

#include "vsep/engine/frame.hpp"
#include "vsep/kernels/depth_integration.hpp"
#include "vsep/kernels/inhibition.hpp"
#include "vsep/kernels/map_scene.hpp"
#include "vsep/kernels/saliency.hpp"
#include "vsep/kernels/saliency_projection.hpp"
#include "vsep/kernels/voxel_grid.hpp"

namespace vsep {

struct PerceptionConfig {
  GridConfig map;
  IntegrationConfig integration;  // max_range_m = d_max^sensor
  /// The image model. Its processing_scale is relative to the camera's full resolution
  /// (the released node ran the model at a quarter of it): frames rendered at render_scale
  /// are processed at processing_scale / render_scale of their size (at most 1).
  SaliencyConfig saliency;
  SaliencyMappingConfig saliency_mapping;  // γ, S^thres, S^IOR, β, stride
  MapSceneConfig scene;
  /// Frame resolution over the camera's full resolution (for the projection stride rule
  /// and the model's processing size); > 0 (the simulator renders at up to 4).
  double render_scale = 0.25;
};

/// Throws std::invalid_argument naming the field.
void validate(const PerceptionConfig& c);

/// The saliency model's own config for frames of this pipeline (see `saliency` above).
[[nodiscard]] SaliencyConfig model_config(const PerceptionConfig& c);

enum class FrameStatus : uint8_t {
  kOk = 0,
  kInvalidPose,        // T_W_C not finite, not rigid, or the camera beyond ±1e6 m
  kInvalidStamp,       // not finite, or not later than the previous frame
  kInvalidIntrinsics,  // not finite, non-positive focal lengths or size, or a pixel's ray
                       // more than 1e4 times as far off the optical axis as along it
  kInvalidImage,       // colour not CV_8UC3, depth not CV_32FC1, or sizes differ from K
  kMemoryCapExceeded,  // the grid would exceed GridConfig::max_memory_bytes
  kInternalError,      // a step failed unexpectedly: a bug (the message says which step and
                       // whether the map had been changed)
};
[[nodiscard]] const char* to_string(FrameStatus s);

struct PerceptionTimings {
  double saliency_ms = 0.0;
  double integration_ms = 0.0;
  double scene_ms = 0.0;
  double projection_ms = 0.0;
  double ior_ms = 0.0;
  double total_ms = 0.0;
};

struct FrameResult {
  FrameStatus status = FrameStatus::kOk;
  std::string message;
  PerceptionTimings timings;
  IntegrationResult integration;
  ProjectionResult projection;
  InhibitionResult inhibition;
  float ior_clock = 0.0f;
  /// The frame's depth was applied to the map: true for every ok frame, and for a
  /// kInternalError raised by a step after integration (the message says so).
  bool map_changed = false;
  double explored_fraction = 0.0;  // ε of the map after the frame
  std::size_t salient_voxels = 0;  // voxels labelled salient after the frame
  [[nodiscard]] bool ok() const { return status == FrameStatus::kOk; }
};

class Perception {
 public:
  explicit Perception(const PerceptionConfig& config);  // validates; throws std::invalid_argument
  ~Perception();
  Perception(Perception&&) noexcept;
  Perception& operator=(Perception&&) noexcept;

  /// Runs the five steps on one frame (see the header comment).
  [[nodiscard]] FrameResult integrate(const CameraFrame& frame);

  [[nodiscard]] const VoxelGrid& map() const { return grid_; }
  /// The Embree scene of the map as of its last successful build or update (see the header
  /// comment on failures).
  [[nodiscard]] const MapScene& scene() const { return *scene_; }
  /// False after a failed scene update, until the next accepted frame (or reset_map) has
  /// rebuilt the scene.
  [[nodiscard]] bool scene_current() const { return !scene_stale_; }
  /// S_ℓ of the last accepted frame (CV_8UC1, the frame's size); empty before the first and
  /// after a frame whose occupancy was applied but whose saliency model failed.
  [[nodiscard]] const cv::Mat& last_saliency() const { return saliency_; }
  [[nodiscard]] uint64_t frames() const { return clock_.frames(); }
  /// The IOR clock: what stamped the map's salient_since values (store it with the map).
  [[nodiscard]] IorClockState clock_state() const { return clock_.state(); }
  [[nodiscard]] const PerceptionConfig& config() const { return config_; }

  /// Replaces the map, e.g. one loaded from a file, together with the state of the IOR clock
  /// that stamped it (clock_state() of the pipeline that built it), so that the decay of its
  /// salient voxels continues where it stopped and later frames must be later than
  /// clock.last_stamp_s. The scene is rebuilt. The grid must have the configured resolution
  /// and bounds (std::invalid_argument otherwise); its other grid parameters are adopted.
  void reset_map(VoxelGrid grid, const IorClockState& clock);

 private:
  friend struct PerceptionTestAccess;
  /// Calls fault_hook_ (tests only) before a step; it may throw to simulate the step failing.
  void before_step(std::string_view step) const {
    if (fault_hook_) fault_hook_(step);
  }

  PerceptionConfig config_;
  VoxelGrid grid_;
  std::unique_ptr<MapScene> scene_;
  bool scene_stale_ = false;  // a scene update failed: rebuild the whole scene next time
  SaliencyModel model_;
  IorClock clock_;  // also the last accepted stamp
  cv::Mat saliency_;
  std::function<void(std::string_view)> fault_hook_;
};

/// Fault injection for tests (tests/test_perception.cpp): the hook is called with a step's
/// name ("model", "integration", "scene", "projection", "inhibition") just before that step
/// runs (also before reset_map's scene build, as "scene"), from the thread that runs it, and
/// may throw to simulate the step failing. An empty hook removes it. Not for production use.
struct PerceptionTestAccess {
  static void set_fault_hook(Perception& p, std::function<void(std::string_view step)> hook) {
    p.fault_hook_ = std::move(hook);
  }
};

}  // namespace vsep
