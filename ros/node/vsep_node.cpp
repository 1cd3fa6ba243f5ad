// vsep_ros: the VSEP planner as a ROS 1 node.
//
//   vsep_ros --bounds MINX,MINY,MINZ,MAXX,MAXY,MAXZ [--config FILE ...] [--set key=value ...]
//            [--world-frame world] [--base-frame base_link] [topics] [name:=value remaps]
//
// Subscribes to the topics `vsep replay` reads (depth, registered colour, camera info; the
// camera pose from TF), integrates every frame it can pair and pose, and runs the
// receding-horizon loop: it plans when the robot (TF world -> base frame) has reached the end
// of its current path, or every --replan-period seconds, and publishes
//   /vsep/path        nav_msgs/Path (latched)
//   /vsep/trajectory  trajectory_msgs/MultiDOFJointTrajectory, times from the motion model
//   /vsep/saliency    sensor_msgs/Image mono8, S_l of each integrated frame
//   /vsep/map         visualization_msgs/MarkerArray, the map in Fig. 6 colours
//   /vsep/trees       visualization_msgs/MarkerArray, the iteration's trees (LINE_LIST)
//   /vsep/status      std_msgs/String: each plan's outcome, skipped frames, planner failures
// A planner failure (no admissible path, mission over) is a status, never a crash. The
// configuration is the same YAML as vsep run's (--config, --set), over the library's defaults
// with camera.frame_scale = 1 (the images are the camera's full resolution).
//
// Threading: one ROS spinner thread runs every callback (ros_io.hpp); the engine's arenas do
// the parallel work inside integrate() and plan().

#include <CLI/CLI.hpp>
#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <deque>
#include <iterator>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "ros_io.hpp"
#include "vsep/engine.hpp"
#include "vsep/io/mission_config.hpp"
#include "vsep/ros1/messages.hpp"
#include "vsep/ros1/replay.hpp"

namespace vsep::ros1 {
namespace {

struct NodeOptions {
  std::vector<std::string> configs, sets;
  std::vector<double> bounds;
  NodeTopics topics;
  std::string world_frame = "world", base_frame = "base_link";
  double sync_tolerance_s = 0.02;
  double replan_period_s = 0.0;       // 0: only when the path's end is reached
  double arrival_tolerance_m = 0.25;  // and yaw within 0.3 rad
  double plan_deadline_s = 0.5;       // per iteration, wall
  double map_period_s = 1.0;
  bool assume_rectified = false;
  int threads = 0;
};

class Node {
 public:
  /// Reads and checks the configuration (std::invalid_argument naming the field); touches no
  /// ROS yet.
  Node(RosIo& io, const NodeOptions& o) : io_(io), o_(o) {
    base_ = io::load_mission_configs(o.configs, o.sets, [] {
      MissionConfig c;
      c.engine.camera.frame_scale = 1.0;
      return c;
    }());
    base_.engine.map.bounds = {Vec3d(o.bounds[0], o.bounds[1], o.bounds[2]),
                               Vec3d(o.bounds[3], o.bounds[4], o.bounds[5])};
    base_.engine.threads = o.threads;
    validate(base_.engine);
  }

  /// Subscribes and starts the timers (after RosIo::connect()).
  void start() {
    io_.on_camera_info(o_.topics, [this](const CameraInfoMsg& m) { info(m); });
    io_.on_depth(o_.topics, [this](const ImageMsg& m) {
      depth_.push_back(m);
      pair();
    });
    io_.on_colour(o_.topics, [this](const ImageMsg& m) {
      colour_.push_back(m);
      while (colour_.size() > 30)
        colour_.pop_front();
      pair();
    });
    io_.every(0.1, [this] {
      pair();  // TF may have caught up with frames that wait for it
      step();
    });
    io_.every(o_.map_period_s, [this] {
      if (engine_) io_.publish_map(map_markers(*engine_->map_snapshot(), header(last_stamp_ns_)));
    });
    status("waiting for " + o_.topics.camera_info + ", " + o_.topics.depth + " and " +
           o_.topics.colour);
  }

 private:
  Header header(int64_t ns) const { return {0, ns, o_.world_frame}; }
  void status(const std::string& s) {
    std::fprintf(stderr, "vsep_ros: %s\n", s.c_str());
    io_.publish_status(s);
  }

  void info(const CameraInfoMsg& m) {
    if (engine_) return;  // one camera; its first info sets the engine up
    try {
      K_ = intrinsics(m, o_.assume_rectified);
    } catch (const MessageError& e) {
      status(std::string("camera info refused: ") + e.what());
      return;
    }
    camera_frame_ = m.header.frame_id;
    MissionConfig c = base_;
    if (std::optional<std::string> note = adopt_camera(c, K_)) status(*note);
    engine_ = std::make_unique<Engine>(c.engine);
    config_ = c;
    status("camera " + std::to_string(K_.width) + "x" + std::to_string(K_.height) +
           ", engine ready");
  }

  void skip(const std::string& why) {
    ++skipped_;
    if (skipped_ == 1 || skipped_ % 50 == 0)
      status("frame skipped (" + std::to_string(skipped_) + " so far): " + why);
    depth_.pop_front();
  }

  /// Pairs the pending depth images with colour images as vsep replay does (the nearest
  /// unused colour image within the tolerance, decided once no nearer one can come) and
  /// integrates those TF can pose, waiting a little for TF. Nothing is paired before the
  /// camera info arrived.
  void pair() {
    if (!engine_) {
      while (depth_.size() > 30)
        skip("no camera info yet on " + o_.topics.camera_info);
      return;
    }
    const int64_t tol = std::llround(o_.sync_tolerance_s * 1e9);
    while (!depth_.empty()) {
      const ImageMsg& d = depth_.front();
      const int64_t t = d.header.stamp_ns;
      // Colour images come in stamp order: once one is later than t + tol, no nearer one will
      // come. Until then, wait (a little: at most 10 depth images wait).
      const int64_t newest_colour = colour_.empty() ? 0 : colour_.back().header.stamp_ns;
      if (newest_colour <= t + tol && depth_.size() <= 10) return;
      auto best = colour_.end();
      for (auto c = colour_.begin(); c != colour_.end(); ++c)
        if (std::llabs(c->header.stamp_ns - t) <= tol &&
            (best == colour_.end() ||
             std::llabs(c->header.stamp_ns - t) < std::llabs(best->header.stamp_ns - t)))
          best = c;
      if (best == colour_.end()) {
        skip("no colour image on " + o_.topics.colour + " within --sync-tolerance");
        continue;
      }
      std::string why;
      // A depth image without a frame id is in its camera info's frame.
      const std::string& frame = d.header.frame_id.empty() ? camera_frame_ : d.header.frame_id;
      const std::optional<Pose> T = io_.lookup(o_.world_frame, frame, t, &why);
      if (!T) {
        const std::optional<int64_t> tf_latest = io_.latest_common_ns(o_.world_frame, frame);
        const bool may_come = !tf_latest || (*tf_latest != 0 && *tf_latest < t);
        if (may_come && depth_.size() <= 10) return;  // TF may catch up
        skip("no pose: " + why);
        continue;
      }
      const ImageMsg colour = *best;
      colour_.erase(colour_.begin(), std::next(best));  // used; the older ones pair with nothing
      integrate(d, colour, *T);
      depth_.pop_front();
    }
  }

  void integrate(const ImageMsg& d, const ImageMsg& c, const Pose& T) {
    CameraFrame f;
    try {
      f.depth_m = depth_metres(d);
      f.bgr = colour_bgr(c);
    } catch (const MessageError& e) {
      status(std::string("frame refused: ") + e.what());
      return;
    }
    f.K = K_;
    f.T_W_C = T;
    f.stamp_s = to_seconds(d.header.stamp_ns);
    const FrameResult r = engine_->integrate(f);
    if (!r.ok()) {
      status(std::string("frame rejected: ") + to_string(r.status) + ": " + r.message);
      return;
    }
    ++frames_;
    last_stamp_ns_ = d.header.stamp_ns;
    const cv::Mat s = engine_->last_saliency();
    if (!s.empty()) {
      cv::Mat s8;
      s.convertTo(s8, CV_8U);
      io_.publish_saliency(image(s8, {0, d.header.stamp_ns, d.header.frame_id}));
    }
  }

  /// The receding-horizon loop, 10 times a second.
  void step() {
    if (!engine_ || frames_ == 0 || over_) return;
    const std::optional<int64_t> latest = io_.latest_common_ns(o_.world_frame, o_.base_frame);
    if (!latest) return;
    const int64_t t_ns = *latest != 0 ? *latest : last_stamp_ns_;  // 0: a static chain
    std::string why;
    const std::optional<Pose> body = io_.lookup(o_.world_frame, o_.base_frame, t_ns, &why);
    if (!body) return;
    const Vec3d x = body->linear().col(0);
    const State4 now{body->translation(), std::atan2(x.y(), x.x())};
    const double t = to_seconds(t_ns);
    bool due = path_.size() < 2;
    if (!due) {
      const State4& end = path_.back();
      due = (end.position - now.position).norm() <= o_.arrival_tolerance_m &&
            std::abs(wrap_angle(end.yaw_rad - now.yaw_rad)) <= 0.3;
    }
    if (!due && o_.replan_period_s > 0.0 && t - planned_at_s_ >= o_.replan_period_s) due = true;
    // After a failure, not again before a second (or the replan period) has passed: each try
    // may take the plan deadline on the only spinner thread.
    if (failed_ && t - planned_at_s_ < std::max(1.0, o_.replan_period_s)) return;
    if (!due || t <= planned_at_s_) return;
    planned_at_s_ = t;
    const PlanResult r = engine_->plan(
        {now, t},
        o_.plan_deadline_s > 0
            ? SteadyClock::now() + std::chrono::microseconds(std::llround(o_.plan_deadline_s * 1e6))
            : no_deadline());
    char b[256];
    std::snprintf(b, sizeof b, "plan at %.3f s (%llu frames): %s, %zu waypoints, %.1f ms, phase %s",
                  t, static_cast<unsigned long long>(frames_), to_string(r.status), r.path.size(),
                  r.timings.total_ms, to_string(r.phase));
    status(b);
    publish_trees(r, t_ns);
    if (r.status == PlanStatus::kMissionOver || r.status == PlanStatus::kExplorationDone) {
      over_ = true;  // the planner has nothing more to do; the node keeps mapping
      status(std::string("no more plans: ") + to_string(r.status));
      return;
    }
    failed_ = !r.has_path();
    if (failed_) return;  // a failure is a status; the robot keeps its last path
    path_ = r.path;
    std::vector<double> times{0.0};
    for (std::size_t i = 1; i < path_.size(); ++i)
      times.push_back(times.back() +
                      travel_time_s(path_[i - 1], path_[i], config_.engine.planner.motion));
    io_.publish_path(header(t_ns), path_);
    io_.publish_trajectory(header(t_ns), path_, times);
  }

  void publish_trees(const PlanResult& r, int64_t t_ns) {
    std::vector<LineListMsg> out;
    const Tree* trees[] = {&r.exploration_tree, &r.saliency_tree};
    const std::array<float, 4> colours[] = {{0.2f, 0.4f, 0.86f, 0.8f}, {1.0f, 0.55f, 0.0f, 0.8f}};
    for (int i = 0; i < 2; ++i) {
      LineListMsg l;
      l.header = header(t_ns);
      l.ns = i == 0 ? "exploration_tree" : "saliency_tree";
      l.rgba = colours[i];
      for (const TreeNode& n : trees[i]->nodes())
        if (n.parent >= 0)
          l.segments.push_back(
              {(*trees[i])[static_cast<std::size_t>(n.parent)].state.position, n.state.position});
      out.push_back(l);
    }
    io_.publish_trees(out);
  }

  RosIo& io_;
  NodeOptions o_;
  MissionConfig base_, config_;
  PinholeIntrinsics K_;
  std::string camera_frame_;  // the camera info's frame id
  std::unique_ptr<Engine> engine_;
  std::deque<ImageMsg> depth_, colour_;
  uint64_t frames_ = 0, skipped_ = 0;
  int64_t last_stamp_ns_ = 0;
  double planned_at_s_ = -1e300;
  bool failed_ = false, over_ = false;
  std::vector<State4> path_;
};

}  // namespace
}  // namespace vsep::ros1

int main(int argc, char** argv) {
  using namespace vsep::ros1;
  try {
    RosIo io(argc, argv, "vsep");  // removes the name:=value remaps from argv
    NodeOptions o;
    CLI::App app{"vsep_ros: the VSEP planner as a ROS 1 node"};
    app.add_option("--bounds", o.bounds, "V^E, MINX,MINY,MINZ,MAXX,MAXY,MAXZ in metres")
        ->required()
        ->expected(6)
        ->delimiter(',');
    app.add_option("--config", o.configs, "mission config file(s), as vsep run takes them")
        ->check(CLI::ExistingFile);
    app.add_option("--set", o.sets, "override a config value, key.path=value");
    app.add_option("--depth-topic", o.topics.depth)->capture_default_str();
    app.add_option("--colour-topic,--color-topic", o.topics.colour)->capture_default_str();
    app.add_option("--camera-info-topic", o.topics.camera_info)->capture_default_str();
    app.add_option("--world-frame", o.world_frame)->capture_default_str();
    app.add_option("--base-frame", o.base_frame, "the robot's body (x forward, z up)")
        ->capture_default_str();
    app.add_option("--sync-tolerance", o.sync_tolerance_s, "colour to depth stamps, s")
        ->capture_default_str();
    app.add_option("--replan-period", o.replan_period_s,
                   "also plan every this many seconds (0: only at the end of the path)")
        ->capture_default_str();
    app.add_option("--arrival-tolerance", o.arrival_tolerance_m,
                   "the end of the path is reached within this distance, m")
        ->capture_default_str();
    app.add_option("--plan-deadline", o.plan_deadline_s, "wall time per iteration, s (0: none)")
        ->capture_default_str();
    app.add_option("--map-period", o.map_period_s, "publish the map every this many s")
        ->check(CLI::PositiveNumber)
        ->capture_default_str();
    app.add_flag("--assume-rectified", o.assume_rectified,
                 "accept a camera info with a non-zero distortion");
    app.add_option("--threads", o.threads, "worker threads (0: all cores)");
    try {
      app.parse(argc, argv);
    } catch (const CLI::ParseError& e) {
      return app.exit(e);
    }
    Node node(io, o);  // the configuration, checked before ROS is contacted
    if (!io.connect()) return 0;
    node.start();
    io.spin();
    return 0;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "vsep_ros: error: %s\n", e.what());
    return 1;
  }
}
