// vsep replay BAG --out DIR [--bounds MINX,MINY,MINZ,MAXX,MAXY,MAXZ] [--config FILE ...]
//             [--set key.path=value ...] [--plan-at T ...] [topics, frames, tolerances]
//
// Integrates a recorded flight (a ROS 1 bag) into a map with the full perception pipeline
// and writes what `vsep integrate` and `vsep run` write: map.vsepmap, map.ply, map.png,
// map_top.png, saliency_NNNN.png, config.yaml, replay.json (the frames used and skipped, and
// why), and plans.csv for --plan-at. The directory is complete or absent (StagedDirectory).
// ros/include/vsep/ros1/replay.hpp has the conventions and the rules.

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <memory>
#include <nlohmann/json.hpp>
#include <set>
#include <string>
#include <vector>

#include "commands.hpp"
#include "run_support.hpp"
#include "vsep/io/atomic_file.hpp"
#include "vsep/io/map_file.hpp"
#include "vsep/io/mission_config.hpp"
#include "vsep/ros1/replay.hpp"

namespace vsep::cli {
namespace {

namespace fs = std::filesystem;

struct ReplayCommand {
  ros1::ReplayOptions replay;
  std::string out = "vsep_replay";
  std::vector<double> bounds;
  bool quiet = false;
};

bool replay_output(const std::string& name) {
  static const std::set<std::string> kNames{"replay.json", "plans.csv", "config.yaml",
                                            "map.vsepmap"};
  return kNames.count(name) > 0 || map_pictures_output(name);
}

nlohmann::json counts_json(const ros1::ReplayCounts& c) {
  nlohmann::json j{{"depth_messages", c.depth_messages},
                   {"colour_messages", c.colour_messages},
                   {"camera_info_messages", c.camera_info_messages},
                   {"tf_messages", c.tf_messages},
                   {"tf_static_messages", c.tf_static_messages},
                   {"saliency_messages", c.saliency_messages},
                   {"paired", c.paired},
                   {"depth_without_colour", c.depth_without_colour},
                   {"colour_unused", c.colour_unused},
                   {"depth_without_saliency", c.without_saliency},
                   {"without_pose", c.without_pose},
                   {"stamp_not_later", c.stamp_not_later},
                   {"integrated", c.integrated}};
  j["rejected"] = nlohmann::json::object();
  for (const auto& [k, v] : c.rejected)
    j["rejected"][k] = v;
  return j;
}

/// One row per waypoint of each --plan-at (the robot's state alone when no path was found);
/// a plan that could not run (no pose at its stamp) has no rows.
std::string plans_csv(const std::vector<ros1::ReplayPlan>& plans) {
  std::string s =
      "plan,t_s,stamp_s,status,phase,exploration_gain,saliency_gain,plan_ms,waypoint,x,y,z,"
      "yaw_rad\n";
  char b[320];
  for (std::size_t i = 0; i < plans.size(); ++i) {
    const ros1::ReplayPlan& p = plans[i];
    if (!p.error.empty()) continue;  // not planned (no pose then): replay.json says why
    const std::string status = to_string(p.result.status);
    const std::vector<State4> none{p.state};
    const std::vector<State4>& path = p.result.path.empty() ? none : p.result.path;
    for (std::size_t w = 0; w < path.size(); ++w) {
      std::snprintf(b, sizeof b, "%zu,%.6f,%.9f,%s,%s,%.6g,%.6g,%.3f,%zu,%.6f,%.6f,%.6f,%.6f\n", i,
                    p.t_s, p.stamp_s, status.c_str(), to_string(p.result.phase),
                    p.result.exploration_gain, p.result.saliency_gain, p.result.timings.total_ms, w,
                    path[w].position.x(), path[w].position.y(), path[w].position.z(),
                    path[w].yaw_rad);
      s += b;
    }
  }
  return s;
}

int run_replay(ReplayCommand& o) {
  if (!o.bounds.empty())
    o.replay.bounds = Aabb{Vec3d(o.bounds[0], o.bounds[1], o.bounds[2]),
                           Vec3d(o.bounds[3], o.bounds[4], o.bounds[5])};
  if (o.replay.bounds && !o.replay.bounds->valid())
    throw std::runtime_error("--bounds: every MAX must be greater than its MIN");
  StagedDirectory dir(o.out, replay_output,
                      "a replay's output");  // refuses a bad --out before reading the bag
  std::fprintf(stderr, "vsep replay %s: depth %s, colour %s, info %s, world frame '%s'\n",
               o.replay.bag.string().c_str(), o.replay.topics.depth.c_str(),
               o.replay.topics.colour.c_str(), o.replay.topics.camera_info.c_str(),
               o.replay.world_frame.c_str());
  if (!o.quiet)
    o.replay.progress = [](std::size_t done, std::size_t all, double t, double eps) {
      if (done % 10 == 0 || done == all)
        std::fprintf(stderr, "\r  frame %zu / %zu   stamp %.3f s   explored %5.1f %%", done, all, t,
                     100.0 * eps);
      if (done == all) std::fprintf(stderr, "\n");
    };
  const ros1::ReplayResult r = ros1::replay(o.replay);
  const ros1::ReplayCounts& c = r.counts;

  std::vector<fs::path> written;
  const fs::path s = dir.staging();
  io::save_map(*r.map, s / "map.vsepmap");
  written.push_back(s / "map.vsepmap");
  MapPictures pic;
  pic.map = r.map.get();
  for (const State4& p : r.camera_path)
    pic.path.push_back(p.position);
  if (!r.camera_path.empty()) pic.start = r.camera_path.front().position;
  for (const ros1::ReplayPlan& p : r.plans) {
    std::vector<Vec3d> pts;
    for (const State4& w : p.result.path)
      pts.push_back(w.position);
    pic.plans.push_back(pts);
    pic.iterations.push_back(p.state.position);
  }
  pic.saliency_images = r.saliency_images;
  pic.saliency_frame_index = r.saliency_frame_index;
  for (const fs::path& p : write_map_pictures(s, pic))
    written.push_back(p);
  io::write_file_atomic(s / "config.yaml", io::to_yaml(r.config));
  written.push_back(s / "config.yaml");
  if (!r.plans.empty()) {
    io::write_file_atomic(s / "plans.csv", plans_csv(r.plans));
    written.push_back(s / "plans.csv");
  }
  nlohmann::json j;
  j["bag"] = o.replay.bag.string();
  j["topics"] = {{"depth", o.replay.topics.depth},
                 {"colour", o.replay.topics.colour},
                 {"camera_info", o.replay.topics.camera_info},
                 {"saliency", o.replay.topics.saliency}};
  j["world_frame"] = o.replay.world_frame;
  j["camera_frame"] = r.camera_frame;
  j["vsep_mission"] = r.from_vsep_mission;
  j["stamp_offset_s"] = r.stamp_offset_s;
  j["frames"] = counts_json(c);
  j["first_stamp_s"] = r.first_stamp_s;
  j["last_stamp_s"] = r.last_stamp_s;
  j["intrinsics"] = {{"fx", r.intrinsics.fx},       {"fy", r.intrinsics.fy},
                     {"cx", r.intrinsics.cx},       {"cy", r.intrinsics.cy},
                     {"width", r.intrinsics.width}, {"height", r.intrinsics.height}};
  const Aabb& b = r.config.engine.map.bounds;
  j["bounds"] = {{"min", {b.min.x(), b.min.y(), b.min.z()}},
                 {"max", {b.max.x(), b.max.y(), b.max.z()}}};
  j["explored_fraction"] = r.map->explored_fraction();
  j["notes"] = r.notes;
  j["plans"] = nlohmann::json::array();
  for (const ros1::ReplayPlan& p : r.plans)
    j["plans"].push_back({{"t_s", p.t_s},
                          {"stamp_s", p.stamp_s},
                          {"pose_from", p.pose_from},
                          {"frames_before", p.frames_before},
                          {"status", p.error.empty() ? to_string(p.result.status) : "no pose"},
                          {"error", p.error},
                          {"waypoints", p.result.path.size()}});
  j["wall_s"] = r.wall_s;
  io::write_file_atomic(s / "replay.json", j.dump(2) + "\n");
  written.push_back(s / "replay.json");
  written = dir.publish(written);

  std::printf("replayed %zu of %zu depth frames (stamps %.3f to %.3f s) in %.1f s wall%s\n",
              c.integrated, c.depth_messages, r.first_stamp_s, r.last_stamp_s, r.wall_s,
              r.from_vsep_mission ? ", with the vsep mission the bag carries" : "");
  std::printf(
      "  skipped: %zu without a colour image, %zu without a pose, %zu stamps not later, %zu "
      "without a saliency image; %zu colour images unused\n",
      c.depth_without_colour, c.without_pose, c.stamp_not_later, c.without_saliency,
      c.colour_unused);
  for (const auto& [status, n] : c.rejected)
    std::printf("  rejected by the pipeline: %zu (%s)\n", n, status.c_str());
  for (const std::string& n : r.notes)
    std::printf("  note: %s\n", n.c_str());
  const VoxelCounts& in = r.map->counts_in_bounds();
  std::printf("map: explored %.2f %% of V^E, %llu occupied (%llu salient, %llu inhibited)\n",
              100.0 * r.map->explored_fraction(), static_cast<unsigned long long>(in.occupied),
              static_cast<unsigned long long>(in.salient),
              static_cast<unsigned long long>(in.inhibited));
  for (const ros1::ReplayPlan& p : r.plans) {
    if (!p.error.empty())
      std::printf("plan at %.3f s (stamp %.3f): not planned: %s\n", p.t_s, p.stamp_s,
                  p.error.c_str());
    else
      std::printf(
          "plan at %.3f s (stamp %.3f) from [%.2f %.2f %.2f] yaw %.2f (%s, after %zu frames): "
          "%s, %zu waypoints, %.2f ms\n",
          p.t_s, p.stamp_s, p.state.position.x(), p.state.position.y(), p.state.position.z(),
          p.state.yaw_rad, p.pose_from.c_str(), p.frames_before, to_string(p.result.status),
          p.result.path.size(), p.result.timings.total_ms);
  }
  std::printf("wrote:\n");
  for (const fs::path& p : written)
    std::printf("  %s\n", p.string().c_str());
  return c.integrated > 0 ? 0 : 1;
}

}  // namespace

void add_replay(CLI::App& app, Runner& run) {
  auto o = std::make_shared<ReplayCommand>();
  CLI::App* cmd = app.add_subcommand(
      "replay", "Integrate a recorded flight (ROS 1 bag) into a map with the perception pipeline");
  cmd->add_option("bag", o->replay.bag, "the bag (.bag)")->required()->check(CLI::ExistingFile);
  cmd->add_option("--out", o->out, "output directory")->capture_default_str();
  cmd->add_option("--bounds", o->bounds,
                  "V^E, MINX,MINY,MINZ,MAXX,MAXY,MAXZ in metres in the world frame (a bag "
                  "recorded by vsep carries its own)")
      ->expected(6)
      ->delimiter(',');
  cmd->add_option("--config", o->replay.configs, "mission config file(s), as vsep run takes them")
      ->check(CLI::ExistingFile);
  cmd->add_option("--set", o->replay.sets, "override a config value, key.path=value");
  cmd->add_option("--plan-at", o->replay.plan_at,
                  "run the planner on the map as it was T seconds after the first usable depth "
                  "image, from the robot's pose then; repeatable")
      ->check(CLI::NonNegativeNumber);
  cmd->add_option("--depth-topic", o->replay.topics.depth, "16UC1 (mm) or 32FC1 (m)")
      ->capture_default_str();
  cmd->add_option("--colour-topic,--color-topic", o->replay.topics.colour,
                  "rgb8, bgr8 or mono8, registered to depth")
      ->capture_default_str();
  cmd->add_option("--camera-info-topic", o->replay.topics.camera_info, "the depth camera's info")
      ->capture_default_str();
  cmd->add_option("--saliency-topic", o->replay.topics.saliency,
                  "mono8 saliency images S_l (same stamps as depth) to use instead of the "
                  "attention model");
  cmd->add_option("--world-frame", o->replay.world_frame, "the fixed frame of the map")
      ->capture_default_str();
  cmd->add_option("--base-frame", o->replay.base_frame,
                  "the robot's body frame, for --plan-at (x forward, z up)")
      ->capture_default_str();
  cmd->add_option("--sync-tolerance", o->replay.sync_tolerance_s,
                  "largest colour-to-depth stamp difference, s")
      ->check(CLI::NonNegativeNumber)
      ->capture_default_str();
  cmd->add_option("--tf-max-gap", o->replay.tf_max_gap_s,
                  "no pose is interpolated across a longer gap between transforms, s")
      ->check(CLI::PositiveNumber)
      ->capture_default_str();
  cmd->add_flag("--assume-rectified", o->replay.assume_rectified,
                "accept a camera info with a non-zero distortion (the images are rectified)");
  cmd->add_option("--saliency-frames", o->replay.saliency_frames, "saliency images to write")
      ->check(CLI::NonNegativeNumber)
      ->capture_default_str();
  cmd->add_option("--threads", o->replay.threads, "worker threads (0: all cores)")
      ->check(CLI::NonNegativeNumber);
  cmd->add_flag("--quiet", o->quiet, "no progress line");
  cmd->callback([o, &run] { run = [o] { return run_replay(*o); }; });
}

}  // namespace vsep::cli
