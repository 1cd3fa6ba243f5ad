#include "vsep/sim/robot.hpp"

#include <tbb/task_group.h>

#include <cmath>
#include <stdexcept>
#include <string>
#include <vector>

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

std::size_t SimRobot::schedule_frames(const State4& a, const State4& b, double t_begin,
                                      double t_end, std::vector<Shot>& shots) {
  std::size_t n = 0;
  for (double t = next_frame_time_s(); t <= t_end; t = next_frame_time_s()) {
    shots.push_back({state_at(a, b, config_.limits, t - t_begin), t, next_frame_});
    ++next_frame_;
    ++n;
  }
  return n;
}

void SimRobot::deliver(std::span<const Shot> shots, const StateFrameSink& sink) const {
  if (!sink || shots.empty()) return;
  auto capture = [&](const Shot& s) { return camera_.capture(s.state, s.stamp_s, s.index); };
  CameraFrame current = capture(shots[0]);
  tbb::task_group renders;
  for (std::size_t i = 0; i < shots.size(); ++i) {
    // Frame i + 1 depends only on its shot and the read-only world, so it is rendered while
    // the sink handles frame i; the sink still sees every frame in order, on this thread.
    CameraFrame next;
    const bool more = i + 1 < shots.size();
    if (more) renders.run([&, i] { next = capture(shots[i + 1]); });
    try {
      sink(current, shots[i].state);
    } catch (...) {
      renders.cancel();  // the frame ahead is not wanted any more
      try {
        renders.wait();  // `next` must not be written after this frame is gone
      } catch (...) {    // the sink's exception is the one to report
      }
      throw;
    }
    if (!more) break;
    renders.wait();  // rethrows the render's exception, if any
    current = std::move(next);
  }
}

FollowResult SimRobot::follow(std::span<const State4> waypoints, const FrameSink& sink) {
  if (!sink) return follow(waypoints, StateFrameSink{});
  return follow(waypoints, StateFrameSink{[&](const CameraFrame& f, const State4&) { sink(f); }});
}

FollowResult SimRobot::hover(double duration_s, const FrameSink& sink) {
  if (!sink) return hover(duration_s, StateFrameSink{});
  return hover(duration_s, StateFrameSink{[&](const CameraFrame& f, const State4&) { sink(f); }});
}

FollowResult SimRobot::follow(std::span<const State4> waypoints, const StateFrameSink& sink) {
  FollowResult result;
  for (const State4& w : waypoints)
    if (!finite(w)) {
      result.status = FollowStatus::kInvalidWaypoint;
      return result;
    }
  const double t_start = time_s_;
  std::vector<Shot> shots;
  if (waypoints.empty()) result.frames += schedule_frames(state_, state_, time_s_, time_s_, shots);
  for (const State4& w : waypoints) {
    const double T = travel_time_s(state_, w, config_.limits);
    const double t_end = time_s_ + T;
    result.frames += schedule_frames(state_, w, time_s_, t_end, shots);
    state_ = interpolate(state_, w, 1.0);
    time_s_ = t_end;
  }
  result.duration_s = time_s_ - t_start;
  deliver(shots, sink);
  return result;
}

FollowResult SimRobot::hover(double duration_s, const StateFrameSink& sink) {
  FollowResult result;
  if (!std::isfinite(duration_s) || duration_s < 0.0) {
    result.status = FollowStatus::kInvalidDuration;
    return result;
  }
  const double t_end = time_s_ + duration_s;
  std::vector<Shot> shots;
  result.frames = schedule_frames(state_, state_, time_s_, t_end, shots);
  time_s_ = t_end;
  result.duration_s = duration_s;
  deliver(shots, sink);
  return result;
}

}  // namespace vsep::sim
