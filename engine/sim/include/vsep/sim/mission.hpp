#pragma once
// A simulated mission: the closed loop of paper §V on one machine.
//
//   robot at the scene's start → (optional) a full turn on the spot to see around it, as
//   NBVP's initialisation does → repeat: Engine::plan at the robot's state → the robot flies
//   the returned path (all of it: the first exploration edge, or the whole second-layer path
//   to ξ_RH, or the first edge in the saliency-driven phase) while the simulator renders its
//   frames at the camera rate into Engine::integrate → until the mission ends.
//
// The mission ends when the endurance is spent (VSEP), when exploration is done (NBVP mode),
// when the saliency-driven phase has no salient voxel left, or when the planner has found no
// path for `max_stalls` iterations in a row (the robot hovers between them, so the map and
// the IOR clock move on). Time is simulated time from the robot model only: planning takes
// no simulated time, and no wall-clock deadline is used, so a mission is deterministic for a
// seed and independent of the thread count.
//
// Threading: run() uses the engine's arenas and the caller's for rendering; one mission per
// object. Lifetime: keeps a reference to the world.

#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "vsep/engine.hpp"
#include "vsep/sim/camera.hpp"
#include "vsep/sim/robot.hpp"
#include "vsep/sim/world.hpp"

namespace vsep {

struct MissionConfig {
  /// The engine; its map.bounds are taken from the scene, its camera is also the simulated
  /// camera (intrinsics, pitch, frame scale = the render scale).
  EngineConfig engine;
  RenderConfig render;  // the simulator's renderer: its own depth range, light, noise
  sim::SaliencySource saliency_source = sim::SaliencySource::kModel;
  double frame_rate_hz = 4.0;  // camera frames (RGB-D and saliency), as the released system
  bool initial_turn = true;
  double stall_hover_s = 1.0;  // hover this long after an iteration without a path
  int max_stalls = 20;
  /// Keep every n-th saliency image in the result (0: none), for reports.
  int keep_saliency_every = 0;
};

/// Throws std::invalid_argument naming the field (the mission's own fields and the
/// simulated camera; the engine's are validate(EngineConfig)'s).
void validate(const MissionConfig& c);

/// The simulated camera of a mission: engine.camera's intrinsics, pitch and frame scale,
/// with the mission's renderer and saliency source.
[[nodiscard]] sim::CameraConfig camera_config(const MissionConfig& c);

enum class MissionEnd : uint8_t { kEnduranceSpent = 0, kExplorationDone, kSaliencyDone, kStalled };
[[nodiscard]] const char* to_string(MissionEnd e);

/// One camera frame of the mission (what the metrics recount from).
struct FrameRecord {
  double stamp_s = 0.0;
  State4 state;  // robot state when the frame was taken
  Pose T_W_C = Pose::Identity();
  FrameStatus status = FrameStatus::kOk;
  PerceptionTimings timings;
  double explored_fraction = 0.0;  // after the frame
  std::size_t salient_voxels = 0;  // labelled salient in the map after the frame
};

/// One planning iteration.
struct IterationRecord {
  double stamp_s = 0.0;
  State4 state;
  PlanStatus status = PlanStatus::kPathFound;
  PlanPhase phase = PlanPhase::kExploration;
  std::vector<State4> path;
  double exploration_gain = 0.0;
  double saliency_gain = 0.0;
  double straight_saliency_gain = 0.0;
  double t_S_max_s = 0.0;
  double zeta = 0.0;
  PlanTimings timings;
};

struct MissionResult {
  MissionEnd end = MissionEnd::kEnduranceSpent;
  double mission_time_s = 0.0;
  double path_length_m = 0.0;
  double exploration_phase_s = 0.0;  // simulated time until exploration was done
  double saliency_driven_phase_s = 0.0;
  std::vector<FrameRecord> frames;
  std::vector<IterationRecord> iterations;
  std::vector<cv::Mat> saliency_images;  // every keep_saliency_every-th S_ℓ (with its frame index)
  std::vector<std::size_t> saliency_frame_index;
  std::shared_ptr<const VoxelGrid> map;  // the final map
  double wall_time_s = 0.0;
};

/// Progress callback: (simulated time, explored fraction, phase), called once per iteration.
using MissionProgress = std::function<void(double t_s, double explored, PlanPhase phase)>;

/// What a recorder of the mission sees (e.g. a ROS bag writer). Every member is optional and
/// is called on the thread of Mission::run. Order: each flown stretch (a path, a hover) gives
/// its frames in time order, then its odometry ticks in time order; iterations come between
/// stretches. An exception ends the mission and propagates out of run(). Observing does not
/// change the mission.
struct MissionObserver {
  /// Each frame given to the engine (after it was integrated), with the robot's exact state
  /// at its stamp (frame.T_W_C = body_pose(body) * camera_mount(pitch)) and the engine's result.
  std::function<void(const CameraFrame& frame, const State4& body, const FrameResult& result)>
      on_frame;
  /// Each planning iteration, as recorded in MissionResult::iterations, with the engine
  /// (its map as the iteration saw it).
  std::function<void(const IterationRecord& iteration, const Engine& engine)> on_iteration;
  /// The robot's state at t_k = k / odometry_rate_hz over the flight (hovers included), each
  /// k once, up to the mission's end.
  std::function<void(double t_s, const State4& state)> on_odometry;
  double odometry_rate_hz = 20.0;
  /// The engine after the mission (e.g. its final map), before run() returns.
  std::function<void(const Engine& engine, double t_s)> on_end;
};

class Mission {
 public:
  Mission(const sim::World& world, const MissionConfig& config);
  [[nodiscard]] MissionResult run(const MissionProgress& progress = {},
                                  const MissionObserver& observer = {});

 private:
  const sim::World& world_;
  MissionConfig config_;
};

}  // namespace vsep
