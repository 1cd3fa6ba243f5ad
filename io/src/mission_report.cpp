#include "vsep/io/mission_report.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "vsep/io/atomic_file.hpp"
#include "vsep/io/mission_config.hpp"

namespace vsep::io {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

constexpr const char* kTrajectoryHeader =
    "frame,stamp_s,x_m,y_m,z_m,yaw_rad,cam_x_m,cam_y_m,cam_z_m,cam_qw,cam_qx,cam_qy,cam_qz,"
    "explored_fraction,salient_voxels,status";

std::string fmt17(double v) {
  char buf[40];
  std::snprintf(buf, sizeof buf, "%.17g", v);
  return buf;
}

std::string trajectory_csv(const MissionResult& m) {
  std::ostringstream s;
  s << kTrajectoryHeader << "\n";
  for (std::size_t i = 0; i < m.frames.size(); ++i) {
    const FrameRecord& f = m.frames[i];
    const Eigen::Quaterniond q(f.T_W_C.linear());
    const Vec3d t = f.T_W_C.translation();
    s << i << ',' << fmt17(f.stamp_s) << ',' << fmt17(f.state.position.x()) << ','
      << fmt17(f.state.position.y()) << ',' << fmt17(f.state.position.z()) << ','
      << fmt17(f.state.yaw_rad) << ',' << fmt17(t.x()) << ',' << fmt17(t.y()) << ',' << fmt17(t.z())
      << ',' << fmt17(q.w()) << ',' << fmt17(q.x()) << ',' << fmt17(q.y()) << ',' << fmt17(q.z())
      << ',' << fmt17(f.explored_fraction) << ',' << f.salient_voxels << ','
      << static_cast<int>(f.status) << "\n";
  }
  return s.str();
}

std::string iterations_csv(const MissionResult& m) {
  std::ostringstream s;
  s << "iteration,stamp_s,x_m,y_m,z_m,yaw_rad,status,phase,exploration_gain_m3,saliency_gain,"
       "straight_saliency_gain,t_S_max_s,zeta,exploration_ms,saliency_ms,total_ms,path_waypoints\n";
  for (std::size_t i = 0; i < m.iterations.size(); ++i) {
    const IterationRecord& it = m.iterations[i];
    s << i << ',' << fmt17(it.stamp_s) << ',' << fmt17(it.state.position.x()) << ','
      << fmt17(it.state.position.y()) << ',' << fmt17(it.state.position.z()) << ','
      << fmt17(it.state.yaw_rad) << ',' << '"' << to_string(it.status) << '"' << ','
      << to_string(it.phase) << ',' << fmt17(it.exploration_gain) << ',' << fmt17(it.saliency_gain)
      << ',' << fmt17(it.straight_saliency_gain) << ',' << fmt17(it.t_S_max_s) << ','
      << fmt17(it.zeta) << ',' << fmt17(it.timings.exploration_ms) << ','
      << fmt17(it.timings.saliency_ms) << ',' << fmt17(it.timings.total_ms) << ',' << it.path.size()
      << "\n";
  }
  return s.str();
}

std::string paths_csv(const MissionResult& m) {
  std::ostringstream s;
  s << "plan,waypoint,x_m,y_m,z_m,yaw_rad\n";
  for (std::size_t i = 0; i < m.iterations.size(); ++i) {
    const std::vector<State4>& path = m.iterations[i].path;
    for (std::size_t k = 0; k < path.size(); ++k)
      s << i << ',' << k << ',' << fmt17(path[k].position.x()) << ',' << fmt17(path[k].position.y())
        << ',' << fmt17(path[k].position.z()) << ',' << fmt17(path[k].yaw_rad) << "\n";
  }
  return s.str();
}

}  // namespace

json metrics_to_json(const RunIdentity& id, const MissionResult& r, const MissionMetrics& m) {
  json j;
  j["scene"] = id.scene;
  j["scene_file"] = id.scene_file;
  j["planner"] = id.planner;
  j["seed"] = id.seed;
  j["end"] = to_string(r.end);
  j["nv_mean"] = m.nv_mean;
  j["nv_per_frame_pct"] = m.nv_per_frame_pct;
  j["nv_mean_map_salient"] = m.nv_mean_map_salient;
  j["nv_per_frame_pct_map_salient"] = m.nv_per_frame_pct_map_salient;
  j["exploration_phase_frames"] = m.exploration_phase_frames;
  j["nv_per_frame_pct_exploration_phase"] = m.nv_per_frame_pct_exploration_phase;
  j["nv_per_frame_pct_saliency_driven_phase"] =  // null without a saliency-driven frame
      m.nv_per_frame_pct_saliency_driven_phase ? json(*m.nv_per_frame_pct_saliency_driven_phase)
                                               : json(nullptr);
  j["gt_salient_voxels"] = m.gt_salient_voxels;
  j["gt_salient_voxels_seen"] = m.gt_salient_voxels_seen;
  j["map_salient_voxels"] = m.map_salient_voxels;
  j["map_labelled_voxels"] = m.labels.labelled;  // ever labelled salient (metrics.hpp)
  j["label_precision"] = m.labels.precision;
  j["label_recall"] = m.labels.recall;
  j["label_recall_seen"] = m.labels.recall_seen;
  j["camera_frames"] = m.camera_frames;
  j["mission_time_s"] = m.mission_time_s;
  j["explored_fraction"] = m.explored_fraction;
  j["explored_reachable"] = m.explored_reachable;
  j["explored_observable"] = m.explored_observable;
  j["path_length_m"] = m.path_length_m;
  j["planning_ms"] = {{"mean", m.planning_ms.mean_ms},
                      {"p95", m.planning_ms.p95_ms},
                      {"max", m.planning_ms.max_ms}};
  j["iterations"] = m.iterations;
  j["exploration_phase_s"] = m.exploration_phase_s;
  j["saliency_driven_phase_s"] = m.saliency_driven_phase_s;
  // Where the wall time goes, per camera frame (means of each step's wall time; the saliency
  // model runs beside integration and the map scene, and the simulator renders the next
  // frame meanwhile, so the steps add up to more than `total`).
  const std::pair<const char*, double PerceptionTimings::*> steps[] = {
      {"saliency", &PerceptionTimings::saliency_ms},
      {"integration", &PerceptionTimings::integration_ms},
      {"map_scene", &PerceptionTimings::scene_ms},
      {"projection", &PerceptionTimings::projection_ms},
      {"ior", &PerceptionTimings::ior_ms},
      {"total", &PerceptionTimings::total_ms}};
  const double nf = std::max<double>(1.0, static_cast<double>(r.frames.size()));
  for (const auto& [name, field] : steps) {
    double sum = 0.0;
    for (const FrameRecord& f : r.frames)
      sum += f.timings.*field;
    j["perception_ms"][name] = sum / nf;
  }
  j["wall_time_s"] = r.wall_time_s;
  j["sim_over_wall"] = m.sim_over_wall;
  // ε over time, one sample per simulated second (the last frame of each second).
  json curve = json::array();
  double next_s = 0.0;
  for (const FrameRecord& f : r.frames) {
    if (f.stamp_s + 1e-9 < next_s) continue;
    curve.push_back({f.stamp_s, f.explored_fraction});
    next_s = std::floor(f.stamp_s) + 1.0;
  }
  if (!r.frames.empty() && (curve.empty() || curve.back()[0] != r.frames.back().stamp_s))
    curve.push_back({r.frames.back().stamp_s, r.frames.back().explored_fraction});
  j["explored_over_time"] = curve;
  return j;
}

void write_text_atomic(const fs::path& path, const std::string& text) {
  try {
    write_file_atomic(path, std::string_view(text));
  } catch (const AtomicWriteError& e) {
    throw ReportFileError(e.what());
  }
}

std::vector<fs::path> write_mission_report(const fs::path& dir, const RunIdentity& id,
                                           const MissionConfig& config,
                                           const MissionResult& mission,
                                           const MissionMetrics& metrics) {
  std::error_code ec;
  fs::create_directories(dir, ec);
  if (ec) throw ReportFileError(dir.string() + ": cannot create the directory: " + ec.message());
  std::vector<fs::path> written;
  auto put = [&](const char* name, const std::string& text) {
    write_text_atomic(dir / name, text);
    written.push_back(dir / name);
  };
  put("metrics.json", metrics_to_json(id, mission, metrics).dump(2) + "\n");
  put("trajectory.csv", trajectory_csv(mission));
  put("iterations.csv", iterations_csv(mission));
  put("paths.csv", paths_csv(mission));
  put("config.yaml", to_yaml(config));
  return written;
}

json read_json(const fs::path& path) {
  const std::string text = read_whole_file_as<ReportFileError>(path);
  try {
    return json::parse(text);
  } catch (const json::parse_error& e) {
    throw ReportFileError(path.string() + ": not valid JSON (byte " + std::to_string(e.byte) +
                          "): " + e.what());
  }
}

std::vector<TrajectoryRow> read_trajectory_csv(const fs::path& path) {
  std::ifstream in(path);
  if (!in) throw ReportFileError(path.string() + ": cannot open");
  std::string line;
  if (!std::getline(in, line) || line != kTrajectoryHeader)
    throw ReportFileError(path.string() + ":1: expected the header '" +
                          std::string(kTrajectoryHeader) + "'");
  std::vector<TrajectoryRow> rows;
  std::size_t line_no = 1;
  while (std::getline(in, line)) {
    ++line_no;
    if (line.empty()) continue;
    std::vector<std::string> f;
    std::stringstream ls(line);
    for (std::string cell; std::getline(ls, cell, ',');)
      f.push_back(cell);
    if (f.size() != 16)
      throw ReportFileError(path.string() + ":" + std::to_string(line_no) +
                            ": expected 16 fields, got " + std::to_string(f.size()));
    auto num = [&](std::size_t i) {
      try {
        std::size_t used = 0;
        const double v = std::stod(f[i], &used);
        if (used != f[i].size()) throw std::invalid_argument("trailing characters");
        return v;
      } catch (const std::exception&) {
        throw ReportFileError(path.string() + ":" + std::to_string(line_no) + ": field " +
                              std::to_string(i + 1) + " is not a number ('" + f[i] + "')");
      }
    };
    TrajectoryRow r;
    r.frame = static_cast<std::size_t>(num(0));
    r.stamp_s = num(1);
    r.state = {{num(2), num(3), num(4)}, num(5)};
    const Eigen::Quaterniond q(num(9), num(10), num(11), num(12));
    r.T_W_C = Pose::Identity();
    r.T_W_C.linear() = q.normalized().toRotationMatrix();
    r.T_W_C.translation() = Vec3d(num(6), num(7), num(8));
    r.explored_fraction = num(13);
    r.salient_voxels = static_cast<std::size_t>(num(14));
    r.status = static_cast<int>(num(15));
    rows.push_back(r);
  }
  return rows;
}

}  // namespace vsep::io
