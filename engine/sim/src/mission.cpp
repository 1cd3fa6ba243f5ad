#include "vsep/sim/mission.hpp"

#include <chrono>
#include <numbers>
#include <stdexcept>

namespace vsep {

sim::CameraConfig camera_config(const MissionConfig& c) {
  sim::CameraConfig cam;
  cam.intrinsics = c.engine.camera.intrinsics;
  cam.render_scale = c.engine.camera.frame_scale;
  cam.pitch_down_rad = c.engine.camera.pitch_down_rad;
  cam.render = c.render;
  cam.saliency_source = c.saliency_source;
  return cam;
}

void validate(const MissionConfig& c) {
  camera_config(c).validate();
  if (!(c.frame_rate_hz > 0.0) || !std::isfinite(c.frame_rate_hz))
    throw std::invalid_argument("MissionConfig: frame_rate_hz must be > 0");
  if (!(c.stall_hover_s > 0.0))
    throw std::invalid_argument("MissionConfig: stall_hover_s must be > 0");
  if (c.max_stalls < 1) throw std::invalid_argument("MissionConfig: max_stalls must be >= 1");
  if (c.keep_saliency_every < 0)
    throw std::invalid_argument("MissionConfig: keep_saliency_every must be >= 0");
}

const char* to_string(MissionEnd e) {
  switch (e) {
    case MissionEnd::kEnduranceSpent:
      return "endurance spent";
    case MissionEnd::kExplorationDone:
      return "exploration done";
    case MissionEnd::kSaliencyDone:
      return "saliency-driven phase complete";
    case MissionEnd::kStalled:
      return "stalled (no path)";
  }
  return "?";
}

Mission::Mission(const sim::World& world, const MissionConfig& config)
    : world_(world), config_(config) {
  config_.engine.map.bounds = world.bounds();
  config_.engine.mission_start_s = 0.0;
  validate(config_);
  validate(config_.engine);
}

namespace {

/// The waypoints of `path` (path[0] is the current state) that fit into `budget_s` of
/// flight; the last one is cut short on its segment when the budget ends inside it.
std::vector<State4> truncate(const std::vector<State4>& path, double budget_s,
                             const MotionLimits& m) {
  std::vector<State4> out;
  for (std::size_t i = 1; i < path.size() && budget_s > 0.0; ++i) {
    const double t = travel_time_s(path[i - 1], path[i], m);
    if (t <= budget_s) {
      out.push_back(path[i]);
      budget_s -= t;
    } else {
      out.push_back(state_at(path[i - 1], path[i], m, budget_s));
      budget_s = 0.0;
    }
  }
  return out;
}

}  // namespace

MissionResult Mission::run(const MissionProgress& progress, const MissionObserver& observer) {
  const auto wall0 = std::chrono::steady_clock::now();
  const double endurance = config_.engine.planner.endurance_s;
  Engine engine(config_.engine);
  sim::SimCamera camera(world_, camera_config(config_));
  sim::RobotConfig robot_config;
  robot_config.limits = config_.engine.planner.motion;
  robot_config.frame_rate_hz = config_.frame_rate_hz;
  sim::SimRobot robot(camera, world_.start(), robot_config, 0.0);

  MissionResult out;
  State4 last = world_.start();
  // Odometry for the observer: the states at k / rate along each flown stretch.
  uint64_t next_odometry = 0;
  auto odometry = [&](const std::vector<State4>& from_here, double t0, double t1) {
    if (!observer.on_odometry || !(observer.odometry_rate_hz > 0.0)) return;
    const MotionLimits& m = robot_config.limits;
    for (;;) {
      const double t = static_cast<double>(next_odometry) / observer.odometry_rate_hz;
      if (t > t1 + 1e-12) return;
      ++next_odometry;
      if (t < t0 - 1e-12) continue;
      // The state at t: along the segments of from_here, flown from t0 (or hovering).
      double begin = t0;
      State4 at = from_here.back();
      for (std::size_t i = 1; i < from_here.size(); ++i) {
        const double dt = travel_time_s(from_here[i - 1], from_here[i], m);
        if (t <= begin + dt) {
          at = state_at(from_here[i - 1], from_here[i], m, t - begin);
          break;
        }
        begin += dt;
      }
      observer.on_odometry(t, at);
    }
  };
  auto sink = [&](const CameraFrame& f, const State4& body) {
    if (f.stamp_s > endurance + 1e-9) return;  // the mission is over
    const FrameResult r = engine.integrate(f);
    if (observer.on_frame) observer.on_frame(f, body, r);
    FrameRecord rec;
    rec.stamp_s = f.stamp_s;
    rec.T_W_C = f.T_W_C;
    const Vec3d forward = f.T_W_C.linear().col(2);  // the optical axis: heading = yaw
    rec.state = {f.T_W_C.translation(), std::atan2(forward.y(), forward.x())};
    rec.explored_fraction = r.explored_fraction;
    rec.salient_voxels = r.salient_voxels;
    rec.status = r.status;
    rec.timings = r.timings;
    out.frames.push_back(rec);
    if (config_.keep_saliency_every > 0 &&
        (out.frames.size() - 1) % static_cast<std::size_t>(config_.keep_saliency_every) == 0) {
      out.saliency_images.push_back(engine.last_saliency());
      out.saliency_frame_index.push_back(out.frames.size() - 1);
    }
  };
  auto fly = [&](const std::vector<State4>& waypoints) {
    const std::vector<State4> cut = truncate(
        [&] {
          std::vector<State4> p{robot.state()};
          p.insert(p.end(), waypoints.begin(), waypoints.end());
          return p;
        }(),
        endurance - robot.time_s(), robot_config.limits);
    for (const State4& w : cut) {
      out.path_length_m += (w.position - last.position).norm();
      last = w;
    }
    std::vector<State4> flown{robot.state()};
    flown.insert(flown.end(), cut.begin(), cut.end());
    const double t0 = robot.time_s();
    (void)robot.follow(cut, sim::SimRobot::StateFrameSink{sink});
    odometry(flown, t0, robot.time_s());
  };
  auto hover = [&](double duration_s) {
    const double t0 = robot.time_s();
    (void)robot.hover(duration_s, sim::SimRobot::StateFrameSink{sink});
    odometry({robot.state()}, t0, robot.time_s());
  };

  if (config_.initial_turn) {
    std::vector<State4> turn;
    for (int q = 1; q <= 4; ++q)
      turn.push_back({world_.start().position,
                      wrap_angle(world_.start().yaw_rad + q * 0.5 * std::numbers::pi)});
    fly(turn);
  } else {
    hover(1e-9);  // the frame at t = 0
  }

  int stalls = 0;
  bool exploration_over = false;
  for (;;) {
    if (robot.time_s() >= endurance - 1e-9) {
      out.end = MissionEnd::kEnduranceSpent;
      break;
    }
    const PlanResult r = engine.plan({robot.state(), robot.time_s()});
    IterationRecord it;
    it.stamp_s = robot.time_s();
    it.state = robot.state();
    it.status = r.status;
    it.phase = r.phase;
    it.path = r.path;
    it.exploration_gain = r.exploration_gain;
    it.saliency_gain = r.saliency_gain;
    it.straight_saliency_gain = r.straight_saliency_gain;
    it.t_S_max_s = r.t_S_max_s;
    it.zeta = r.zeta;
    it.timings = r.timings;
    out.iterations.push_back(std::move(it));
    if (observer.on_iteration) observer.on_iteration(out.iterations.back(), engine);
    if (!exploration_over && r.phase == PlanPhase::kSaliencyDriven) {
      exploration_over = true;
      out.exploration_phase_s = robot.time_s();
    }
    if (progress) progress(robot.time_s(), engine.map_snapshot()->explored_fraction(), r.phase);

    if (r.status == PlanStatus::kExplorationDone) {
      out.end = MissionEnd::kExplorationDone;
      if (!exploration_over) out.exploration_phase_s = robot.time_s();
      break;
    }
    if (r.status == PlanStatus::kMissionOver) {
      out.end = r.phase == PlanPhase::kSaliencyDriven && !r.endurance_limited
                    ? MissionEnd::kSaliencyDone
                    : MissionEnd::kEnduranceSpent;
      break;
    }
    if (!r.has_path()) {
      if (++stalls >= config_.max_stalls) {
        out.end = MissionEnd::kStalled;
        break;
      }
      hover(std::min(config_.stall_hover_s, endurance - robot.time_s()));
      continue;
    }
    stalls = 0;
    fly(std::vector<State4>(r.path.begin() + 1, r.path.end()));
  }
  out.mission_time_s = robot.time_s();
  if (!exploration_over && out.end != MissionEnd::kExplorationDone)
    out.exploration_phase_s = out.mission_time_s;
  out.saliency_driven_phase_s = out.mission_time_s - out.exploration_phase_s;
  out.map = engine.map_snapshot();
  if (observer.on_end) observer.on_end(engine, out.mission_time_s);
  out.wall_time_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0).count();
  return out;
}

}  // namespace vsep
