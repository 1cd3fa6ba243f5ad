#pragma once
// The simulated robot: flies paths of waypoints with the motion model of motion.hpp and
// takes a camera frame at a fixed rate, on simulated time only (never the wall clock).
//
// Frame schedule: frames are taken at t_k = t_0 + k / frame_rate_hz, k = 0, 1, 2, ...
// (t_0 the robot's start time), each exactly once, with the exact state at t_k. A call to
// follow() takes every frame with t_k <= the time at which it arrives at the last waypoint,
// so the first call also takes the frame at t_0, and consecutive calls neither repeat nor skip
// a frame. Stamps are computed from k, so they do not drift.
//
// Threading and lifetime: not thread-safe (one robot, one caller); keeps a reference to the
// camera, which must outlive it. A call first flies its whole path (state() and time_s() are
// at its end when the sink runs), then calls the sink on the calling thread, in time order,
// once per frame. While the sink handles frame k, frame k + 1 is rendered on a TBB task, so
// the sink must not change the camera or its world; frames are the same as rendered one by one.
// An exception from the sink or the renderer ends the call: the robot stays at the path's end
// and the frames after the failing one are not delivered (frames_taken() counts them).

#include <cstdint>
#include <functional>
#include <span>
#include <vector>

#include "vsep/engine/frame.hpp"
#include "vsep/engine/motion.hpp"
#include "vsep/sim/camera.hpp"

namespace vsep::sim {

struct RobotConfig {
  MotionLimits limits;         // v_t, psi_dot_max
  double frame_rate_hz = 4.0;  // saliency frames, as the released system

  /// Throws std::invalid_argument naming the field.
  void validate() const;
};

enum class FollowStatus {
  kOk = 0,
  kInvalidWaypoint,  // a waypoint is not finite: nothing flown, no frame taken
  kInvalidDuration,  // hover: duration negative or not finite: nothing done
};

struct FollowResult {
  FollowStatus status = FollowStatus::kOk;
  std::size_t frames = 0;   // frames taken during this call
  double duration_s = 0.0;  // simulated time flown
  [[nodiscard]] bool ok() const { return status == FollowStatus::kOk; }
};

class SimRobot {
 public:
  using FrameSink = std::function<void(const CameraFrame&)>;
  /// A sink that also gets the robot's exact state at the frame's stamp (frame.T_W_C is
  /// camera().T_W_C(state)), e.g. to record the body pose beside the frame.
  using StateFrameSink = std::function<void(const CameraFrame&, const State4&)>;

  /// Validates the config and the start state (std::invalid_argument naming the field).
  SimRobot(const SimCamera& camera, const State4& start, const RobotConfig& config,
           double start_time_s = 0.0);

  /// Flies straight segments from the current state through each waypoint in turn and
  /// passes every frame due on the way to `sink`.
  FollowResult follow(std::span<const State4> waypoints, const FrameSink& sink);
  FollowResult follow(std::span<const State4> waypoints, const StateFrameSink& sink);
  /// Stays in place for duration_s, taking the frames due.
  FollowResult hover(double duration_s, const FrameSink& sink);
  FollowResult hover(double duration_s, const StateFrameSink& sink);

  [[nodiscard]] const State4& state() const { return state_; }
  [[nodiscard]] double time_s() const { return time_s_; }
  [[nodiscard]] uint64_t frames_taken() const { return next_frame_; }
  /// Stamp of the next frame to be taken.
  [[nodiscard]] double next_frame_time_s() const;
  [[nodiscard]] const RobotConfig& config() const { return config_; }

 private:
  /// A frame due: the exact state at its stamp, and its index k (the render's noise stream).
  struct Shot {
    State4 state;
    double stamp_s = 0.0;
    uint64_t index = 0;
  };
  /// Appends the frames due in [.., t_end] along the segment a -> b that started at t_begin.
  std::size_t schedule_frames(const State4& a, const State4& b, double t_begin, double t_end,
                              std::vector<Shot>& shots);
  /// Renders the shots and passes them to the sink in order (nothing rendered without one).
  void deliver(std::span<const Shot> shots, const StateFrameSink& sink) const;

  const SimCamera& camera_;
  RobotConfig config_;
  State4 state_;
  double start_time_s_ = 0.0;
  double time_s_ = 0.0;
  uint64_t next_frame_ = 0;
};

}  // namespace vsep::sim
