#include "vsep/engine/sim/robot.hpp"

#include <cmath>
#include <stdexcept>
#include <string>

namespace vsep::sim {
namespace {

bool finite(const State4& s) {
  return s.position.allFinite() && std::isfinite(s.yaw_rad);
}

}  // namespace

void RobotConfig::validate() const {
  try {
    limits.validate();
  } catch (const std::invalid_argument& e) {
    throw std::invalid_argument(std::string("RobotConfig.limits: ") + e.what());
  }
  if (!std::isfinite(frame_rate_hz) || frame_rate_hz <= 0.0)
    throw std::invalid_argument("RobotConfig.frame_rate_hz must be finite and > 0");
}

SimRobot::SimRobot(const SimCamera& camera, const State4& start, const RobotConfig& config,
                   double start_time_s)
    : camera_(camera),
      config_(config),
      state_(start),
      start_time_s_(start_time_s),
      time_s_(start_time_s) {
  config_.validate();
  if (!finite(start)) throw std::invalid_argument("SimRobot: start state is not finite");
  if (!std::isfinite(start_time_s))
    throw std::invalid_argument("SimRobot: start_time_s is not finite");
  state_.yaw_rad = wrap_angle(state_.yaw_rad);
}

double SimRobot::next_frame_time_s() const {
  return start_time_s_ + static_cast<double>(next_frame_) / config_.frame_rate_hz;
}

std::size_t SimRobot::take_frames(const State4& a, const State4& b, double t_begin, double t_end,
                                  const FrameSink& sink) {
  std::size_t n = 0;
  for (double t = next_frame_time_s(); t <= t_end; t = next_frame_time_s()) {
    const State4 xi = state_at(a, b, config_.limits, t - t_begin);
    if (sink) sink(camera_.capture(xi, t, next_frame_));
    ++next_frame_;
    ++n;
  }
  return n;
}

FollowResult SimRobot::follow(std::span<const State4> waypoints, const FrameSink& sink) {
  FollowResult result;
  for (const State4& w : waypoints)
    if (!finite(w)) {
      result.status = FollowStatus::kInvalidWaypoint;
      return result;
    }
  const double t_start = time_s_;
  if (waypoints.empty()) result.frames += take_frames(state_, state_, time_s_, time_s_, sink);
  for (const State4& w : waypoints) {
    const double T = travel_time_s(state_, w, config_.limits);
    const double t_end = time_s_ + T;
    result.frames += take_frames(state_, w, time_s_, t_end, sink);
    state_ = interpolate(state_, w, 1.0);
    time_s_ = t_end;
  }
  result.duration_s = time_s_ - t_start;
  return result;
}

FollowResult SimRobot::hover(double duration_s, const FrameSink& sink) {
  FollowResult result;
  if (!std::isfinite(duration_s) || duration_s < 0.0) {
    result.status = FollowStatus::kInvalidDuration;
    return result;
  }
  const double t_end = time_s_ + duration_s;
  result.frames = take_frames(state_, state_, time_s_, t_end, sink);
  time_s_ = t_end;
  result.duration_s = duration_s;
  return result;
}

}  // namespace vsep::sim
