#include "run_support.hpp"

#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <set>
#include <stdexcept>
#include <string>

#include "images.hpp"
#include "vsep/io/atomic_file.hpp"
#include "vsep/io/map_export.hpp"
#include "vsep/io/map_file.hpp"
#include "vsep/io/mission_config.hpp"
#include "vsep/io/mission_report.hpp"

namespace vsep::cli {
namespace {

namespace fs = std::filesystem;

// Fig. 6 of the paper (BGR).
const cv::Vec3b kSalient(0, 140, 255);    // orange
const cv::Vec3b kInhibited(60, 180, 60);  // green
const cv::Vec3b kNormal(200, 110, 40);    // blue
const cv::Vec3b kFree(225, 225, 225);
const cv::Vec3b kUnknown(70, 70, 70);

/// Two FNV-1a 64-bit hashes with different offsets: a cache key, not a defence.
struct Hash128 {
  uint64_t a = 0xcbf29ce484222325ull, b = 0x84222325cbf29ce4ull;
  void bytes(const void* p, std::size_t n) {
    const auto* c = static_cast<const unsigned char*>(p);
    for (std::size_t i = 0; i < n; ++i) {
      a = (a ^ c[i]) * 0x100000001b3ull;
      b = (b ^ c[i]) * 0x100000001b3ull + 0x9e37ull;
    }
  }
  template <typename T>
  void add(const T& v) {
    bytes(&v, sizeof v);
  }
  [[nodiscard]] std::string hex() const {
    char buf[40];
    std::snprintf(buf, sizeof buf, "%016llx%016llx", static_cast<unsigned long long>(a),
                  static_cast<unsigned long long>(b));
    return buf;
  }
};

constexpr char kObservableMagic[8] = {'V', 'S', 'E', 'P', 'O', 'B', 'S', '1'};
/// Part of the cache key: raise it when observable_voxels() changes what it computes. (Not
/// raised for the frontier method, which computes the same union:
/// docs/kernels/observable_volume.md.)
constexpr int kObservableVersion = 2;

}  // namespace

std::vector<VoxelKey> observable_voxels_cached(
    const sim::World& world, const MissionConfig& config, const fs::path& cache_dir,
    const std::function<void(const ObservableStats&)>& progress) {
  ObservableConfig oc;
  oc.progress = progress;
  if (cache_dir.empty()) return observable_voxels(world, config, oc);
  Hash128 h;
  const sim::SceneSpec& s = world.spec();
  for (const Vec3d& v : {s.bounds.min, s.bounds.max, s.start.position})
    h.add(v);
  h.add(s.start.yaw_rad);
  for (const sim::ObjectSpec& o : s.objects) {
    h.add(o.parts.size());
    for (const sim::PartSpec& p : o.parts) {
      h.add(p.kind);
      const Eigen::Matrix4d T = p.T_W_P.matrix();
      h.bytes(T.data(), sizeof(double) * 16);
      h.add(p.size);
      h.add(p.radius_m);
      h.add(p.height_m);
      h.add(p.segments);
      h.add(p.mesh_vertices.size());
      h.bytes(p.mesh_vertices.data(), sizeof(Vec3f) * p.mesh_vertices.size());
      h.add(p.mesh_triangles.size());
      h.bytes(p.mesh_triangles.data(), sizeof(p.mesh_triangles[0]) * p.mesh_triangles.size());
    }
  }
  h.add(kObservableVersion);
  const ObservableConfig estimate;  // the defaults observable_voxels uses
  h.add(estimate.spacing_m);
  h.add(estimate.yaws);
  h.add(estimate.render_scale);
  h.add(estimate.method);
  h.add(estimate.coarse_spacing_m);
  h.add(estimate.views_per_block);
  const RenderConfig& render = config.render;  // not all of it is in to_yaml
  h.add(render.max_depth_m);
  MissionConfig normal = config;
  normal.engine.planner.mode = PlannerMode::kVsep;
  normal.engine.planner.seed = 0;
  normal.engine.planner.endurance_s = MissionConfig{}.engine.planner.endurance_s;
  normal.engine.threads = 0;
  const std::string yaml = io::to_yaml(normal);
  h.bytes(yaml.data(), yaml.size());
  const fs::path file = cache_dir / ("observable-" + h.hex() + ".bin");

  std::error_code ec;
  if (fs::exists(file, ec)) {
    try {
      const std::string data = io::read_whole_file(file);
      uint64_t n = 0;
      if (data.size() >= 16 && std::equal(kObservableMagic, kObservableMagic + 8, data.data())) {
        std::memcpy(&n, data.data() + 8, 8);
        if (data.size() == 16 + n * sizeof(VoxelKey)) {
          std::vector<VoxelKey> keys(n);
          if (n > 0) std::memcpy(keys.data(), data.data() + 16, n * sizeof(VoxelKey));
          if (std::is_sorted(keys.begin(), keys.end())) return keys;
        }
      }
    } catch (const std::exception&) {  // unreadable: computed again below
    }
    std::fprintf(stderr, "warning: %s is not an observable-volume file; computing it again\n",
                 file.c_str());
  }
  std::vector<VoxelKey> keys = observable_voxels(world, config, oc);
  std::string data(kObservableMagic, 8);
  const uint64_t n = keys.size();
  data.append(reinterpret_cast<const char*>(&n), 8);
  data.append(reinterpret_cast<const char*>(keys.data()), n * sizeof(VoxelKey));
  // The estimate is made: a cache that cannot be written costs the next run its time, not
  // this run its result (vsep run computes it after the mission has flown).
  fs::create_directories(cache_dir, ec);
  try {
    if (ec) throw std::runtime_error("cannot create it: " + ec.message());
    io::write_file_atomic(file, std::string_view(data));
  } catch (const std::exception& e) {
    std::fprintf(stderr, "warning: --cache %s: %s; the estimate is not kept\n", cache_dir.c_str(),
                 e.what());
  }
  return keys;
}

std::string join(const std::vector<std::string>& parts) {
  std::string out;
  for (const std::string& p : parts)
    out += (out.empty() ? "" : ", ") + p;
  return out;
}

void print_metrics(const MissionMetrics& m, std::size_t observable_voxels) {
  std::printf("mission time %.1f s, %zu camera frames, %zu planning iterations, path %.1f m\n",
              m.mission_time_s, m.camera_frames, m.iterations, m.path_length_m);
  std::printf(
      "explored: %.1f %% of V^E, %.1f %% of the reachable volume, %.1f %% of the observable volume "
      "(%zu voxels)\n",
      100.0 * m.explored_fraction, 100.0 * m.explored_reachable, 100.0 * m.explored_observable,
      observable_voxels);
  std::printf(
      "N_V: nv_mean %.2f over %zu ground-truth salient voxels (%zu seen at all), nv_per_frame_pct "
      "%.2f %%\n",
      m.nv_mean, m.gt_salient_voxels, m.gt_salient_voxels_seen, m.nv_per_frame_pct);
  std::printf("     over the %zu voxels the map labelled salient: nv_mean %.2f\n",
              m.map_salient_voxels, m.nv_mean_map_salient);
  std::printf(
      "labels: %zu voxels ever labelled salient, precision %.2f (within one voxel of a salient "
      "surface), recall %.2f of the ground-truth salient voxels (%.2f of those seen)\n",
      m.labels.labelled, m.labels.precision, m.labels.recall, m.labels.recall_seen);
  std::printf("     nv_per_frame_pct by phase: exploration %.2f %% (%zu frames)",
              m.nv_per_frame_pct_exploration_phase, m.exploration_phase_frames);
  if (m.nv_per_frame_pct_saliency_driven_phase)
    std::printf(", saliency-driven %.2f %% (%zu frames)\n",
                *m.nv_per_frame_pct_saliency_driven_phase,
                m.camera_frames - m.exploration_phase_frames);
  else
    std::printf(", no saliency-driven phase\n");
  std::printf(
      "planning: mean %.1f ms, p95 %.1f ms, max %.1f ms; phases: exploration %.1f s, "
      "saliency-driven %.1f s\n",
      m.planning_ms.mean_ms, m.planning_ms.p95_ms, m.planning_ms.max_ms, m.exploration_phase_s,
      m.saliency_driven_phase_s);
  std::printf("speed: %.1fx real time\n", m.sim_over_wall);
}

std::vector<fs::path> write_mission_pictures(const fs::path& dir, const sim::World& world,
                                             const MissionConfig& config, const MissionResult& r) {
  (void)config;
  MapPictures p;
  p.map = r.map.get();
  for (const FrameRecord& f : r.frames)
    p.path.push_back(f.state.position);
  for (const IterationRecord& it : r.iterations)
    p.iterations.push_back(it.state.position);
  p.start = world.start().position;
  p.saliency_images = r.saliency_images;
  p.saliency_frame_index = r.saliency_frame_index;
  return write_map_pictures(dir, p);
}

bool map_pictures_output(const std::string& name) {
  if (name == "map_top.png" || name == "map.png" || name == "map.ply") return true;
  // saliency_NNNN.png
  return name.size() > 13 && name.rfind("saliency_", 0) == 0 &&
         name.compare(name.size() - 4, 4, ".png") == 0 &&
         name.find_first_not_of("0123456789", 9) == name.size() - 4;
}

std::vector<fs::path> write_map_pictures(const fs::path& dir, const MapPictures& r) {
  std::vector<fs::path> written;
  const VoxelGrid& map = *r.map;
  const VoxelKey lo = map.bounds_min_key(), hi = map.bounds_max_key();
  const int nx = hi.x - lo.x + 1, ny = hi.y - lo.y + 1;
  const int px = std::clamp(900 / std::max(nx, ny), 2, 24);  // pixels per voxel
  // Column summary: the highest occupied voxel (its state and height), else free/unknown.
  cv::Mat img(ny * px, nx * px, CV_8UC3, cv::Scalar(kUnknown[0], kUnknown[1], kUnknown[2]));
  std::vector<int> top(static_cast<std::size_t>(nx * ny), INT32_MIN);
  std::vector<VoxelState> top_state(top.size(), VoxelState::kUnknown);
  std::vector<uint8_t> any_free(top.size(), 0);
  // Floor and ceiling would hide everything: only the band between them is drawn, without
  // the voxels within 0.3 m of the bounds' bottom and top (at least one voxel each; all of
  // them when the bounds are too low for a band).
  const int cut = std::max(1, static_cast<int>(std::ceil(0.3 / map.resolution() - 1e-9)));
  int z_lo = lo.z + cut, z_hi = hi.z - cut;
  if (z_lo > z_hi) z_lo = lo.z, z_hi = hi.z;
  map.for_each_known_voxel([&](const VoxelKey& k, VoxelState s) {
    if (!map.in_bounds(k) || k.z < z_lo || k.z > z_hi) return;
    const std::size_t c = static_cast<std::size_t>((k.y - lo.y) * nx + (k.x - lo.x));
    if (s == VoxelState::kFree) {
      any_free[c] = 1;
    } else if (is_occupied(s) && k.z > top[c]) {
      top[c] = k.z;
      top_state[c] = s;
    }
  });
  const double zspan = std::max(1, z_hi - z_lo);
  for (int y = 0; y < ny; ++y)
    for (int x = 0; x < nx; ++x) {
      const std::size_t c = static_cast<std::size_t>(y * nx + x);
      cv::Vec3b col = any_free[c] ? kFree : kUnknown;
      if (top[c] != INT32_MIN) {
        col = top_state[c] == VoxelState::kOccupiedSalient     ? kSalient
              : top_state[c] == VoxelState::kOccupiedInhibited ? kInhibited
                                                               : kNormal;
        const double shade = 0.55 + 0.45 * std::clamp((top[c] - z_lo) / zspan, 0.0, 1.0);
        for (int i = 0; i < 3; ++i)
          col[i] = static_cast<uint8_t>(col[i] * shade);
      }
      // Image rows grow downwards; y grows upwards (north up).
      cv::rectangle(img, cv::Rect(x * px, (ny - 1 - y) * px, px, px),
                    cv::Scalar(col[0], col[1], col[2]), cv::FILLED);
    }
  auto to_px = [&](const Vec3d& p) {
    const double fx = (p.x() - map.bounds().min.x()) / map.resolution();
    const double fy = (p.y() - map.bounds().min.y()) / map.resolution();
    return cv::Point(static_cast<int>(std::lround(fx * px)),
                     static_cast<int>(std::lround((ny - fy) * px)));
  };
  for (std::size_t i = 1; i < r.path.size(); ++i)
    cv::line(img, to_px(r.path[i - 1]), to_px(r.path[i]), cv::Scalar(20, 20, 20),
             std::max(2, px / 4), cv::LINE_AA);
  for (const Vec3d& it : r.iterations)
    cv::circle(img, to_px(it), std::max(2, px / 3), cv::Scalar(255, 255, 255), cv::FILLED,
               cv::LINE_AA);
  for (const std::vector<Vec3d>& plan : r.plans) {
    for (std::size_t i = 1; i < plan.size(); ++i)
      cv::line(img, to_px(plan[i - 1]), to_px(plan[i]), cv::Scalar(200, 0, 200),
               std::max(2, px / 4), cv::LINE_AA);
    if (!plan.empty())
      cv::circle(img, to_px(plan.back()), std::max(3, px / 2), cv::Scalar(200, 0, 200), cv::FILLED,
                 cv::LINE_AA);
  }
  if (r.start)
    cv::drawMarker(img, to_px(*r.start), cv::Scalar(0, 0, 230), cv::MARKER_STAR,
                   std::clamp(4 * px, 12, 40), 2);
  // Legend.
  const int lh = 22;
  cv::Mat legend(lh * 6, img.cols, CV_8UC3, cv::Scalar(255, 255, 255));
  const std::pair<cv::Vec3b, const char*> items[] = {{kSalient, "salient"},
                                                     {kInhibited, "inhibited"},
                                                     {kNormal, "occupied (normal)"},
                                                     {kFree, "free"},
                                                     {kUnknown, "unknown"}};
  for (int i = 0; i < 5; ++i) {
    const int row = i * lh + 4;
    cv::rectangle(legend, cv::Rect(8, row, 16, 14),
                  cv::Scalar(items[i].first[0], items[i].first[1], items[i].first[2]), cv::FILLED);
    cv::putText(legend, items[i].second, cv::Point(30, row + 12), cv::FONT_HERSHEY_SIMPLEX, 0.45,
                cv::Scalar(0, 0, 0), 1, cv::LINE_AA);
  }
  cv::putText(legend,
              r.plans.empty() ? "top-down, north up, floor and ceiling left out; path black, "
                                "planning iterations white, start red"
                              : "top-down, north up, floor and ceiling left out; path black, "
                                "planned paths (--plan-at) magenta, start red",
              cv::Point(8, 5 * lh + 16), cv::FONT_HERSHEY_SIMPLEX, 0.4, cv::Scalar(0, 0, 0), 1,
              cv::LINE_AA);
  cv::Mat out;
  cv::vconcat(img, legend, out);
  write_image(dir / "map_top.png", out);
  written.push_back(dir / "map_top.png");

  // The 3D view (Embree render of the occupied voxels) with the flown path, and the PLY.
  io::MapRenderOptions view;
  for (const Vec3d& p : r.path)
    if (view.path_W.empty() || (p - view.path_W.back()).norm() > 0.02) view.path_W.push_back(p);
  view.path_thickness_px = 3;
  if (r.start) view.markers.push_back({*r.start, {220, 20, 20}, 8});
  if (!r.path.empty()) view.markers.push_back({r.path.back(), {20, 20, 20}, 6});
  for (const std::vector<Vec3d>& plan : r.plans)
    for (const Vec3d& p : plan)
      view.markers.push_back({p, {200, 0, 200}, 4});
  (void)io::render_map_png(map, dir / "map.png", view);
  written.push_back(dir / "map.png");
  (void)io::write_map_ply(map, dir / "map.ply");
  written.push_back(dir / "map.ply");

  for (std::size_t i = 0; i < r.saliency_images.size(); ++i) {
    cv::Mat s8;
    r.saliency_images[i].convertTo(s8, CV_8U);
    cv::Mat colour;
    cv::applyColorMap(s8, colour, cv::COLORMAP_INFERNO);
    char name[64];
    std::snprintf(name, sizeof name, "saliency_%04zu.png", r.saliency_frame_index[i]);
    write_image(dir / name, colour);
    written.push_back(dir / name);
  }
  return written;
}

double paired_endurance_s(const fs::path& nbvp_run_dir, double ratio) {
  const fs::path metrics = nbvp_run_dir / "metrics.json";
  if (!fs::exists(metrics))
    throw std::runtime_error("the NBVP mission this one is paired with (" + nbvp_run_dir.string() +
                             ") has no metrics.json: it has not run, or it failed");
  const nlohmann::json m = io::read_json(metrics);
  if (!m.contains("mission_time_s") || !m["mission_time_s"].is_number() ||
      !(m["mission_time_s"].get<double>() > 0.0))
    throw std::runtime_error(metrics.string() + ": no positive mission_time_s");
  return ratio * m["mission_time_s"].get<double>();
}

namespace {

/// `dir` without a trailing separator or dot components ("out/" and "out/." are "out").
fs::path clean(const fs::path& dir) {
  fs::path p = dir.lexically_normal();
  if (!p.empty() && p.filename().empty()) p = p.parent_path();
  if (p.empty() || p == "." || p == ".." || p == p.root_path())
    throw std::runtime_error("--out " + dir.string() +
                             ": a mission needs a directory of its own (e.g. --out run1)");
  return p;
}

/// Whether `name` is a file that run_and_write() writes into a mission directory.
bool mission_output(const std::string& name) {
  static const std::set<std::string> kNames{"metrics.json", "trajectory.csv", "iterations.csv",
                                            "paths.csv",    "config.yaml",    "map.vsepmap"};
  return kNames.count(name) > 0 || map_pictures_output(name);
}

/// Refuses a `dir` that new outputs may not replace. Replaceable: absent, or a directory that
/// holds only files `is_output` accepts (a user's own file in it, or a directory that is not
/// ours, is never deleted), and neither the working directory nor one of its parents.
void check_replaceable(const fs::path& dir,
                       const std::function<bool(const std::string&)>& is_output,
                       const std::string& what) {
  if (!fs::exists(dir)) return;
  if (!fs::is_directory(dir))
    throw std::runtime_error(dir.string() + " exists and is not a directory");
  const fs::path here = fs::current_path(), it = fs::canonical(dir);
  for (fs::path p = here; !p.empty(); p = p.parent_path()) {
    if (p == it)
      throw std::runtime_error("--out " + dir.string() +
                               " is the working directory or one of its parents; the outputs "
                               "need a directory of their own (e.g. --out run1)");
    if (p == p.root_path()) break;
  }
  for (const fs::directory_entry& e : fs::directory_iterator(dir))
    if (!e.is_regular_file() || !is_output(e.path().filename().string()))
      throw std::runtime_error(dir.string() + " exists and holds " + e.path().filename().string() +
                               ", which is not " + what +
                               "; vsep replaces its output directory as a whole, so "
                               "choose another --out (or move that file away)");
}

/// "<host>-<pid>", unique among the processes that may write next to each other on a shared
/// filesystem.
std::string process_tag() {
  char host[256] = {};
  if (::gethostname(host, sizeof host - 1) != 0) host[0] = '\0';
  return std::string(host[0] != '\0' ? host : "host") + "-" + std::to_string(::getpid());
}

}  // namespace

StagedDirectory::StagedDirectory(const fs::path& out,
                                 std::function<bool(const std::string& name)> is_output,
                                 std::string what)
    : final_(clean(out)),
      is_output_(std::move(is_output)),
      what_(std::move(what)),
      tag_(process_tag()) {
  check_replaceable(final_, is_output_, what_);  // before the work, not after it
  // A name of this process's own, so that two runs with the same --out cannot mix their
  // files. A run killed while it writes leaves its staging directory, which nothing reads.
  staging_ = final_.string() + ".vsep-partial-" + tag_;
}

const fs::path& StagedDirectory::staging() {
  if (!created_) {
    fs::remove_all(staging_);
    fs::create_directories(staging_);
    created_ = true;
  }
  return staging_;
}

StagedDirectory::~StagedDirectory() {
  if (published_ || !created_) return;
  std::error_code ec;
  fs::remove_all(staging_, ec);
}

std::vector<fs::path> StagedDirectory::publish(const std::vector<fs::path>& paths) {
  check_replaceable(final_, is_output_, what_);
  const fs::path old = final_.string() + ".vsep-old-" + tag_;
  (void)staging();  // an empty output is still an output
  const bool had_old = fs::exists(final_);
  if (had_old) {
    fs::remove_all(old);
    fs::rename(final_, old);
  }
  try {
    fs::rename(staging_, final_);
  } catch (...) {
    std::error_code ec;
    if (had_old) fs::rename(old, final_, ec);  // the previous outputs stay where they were
    throw;
  }
  published_ = true;
  fs::remove_all(old);
  std::vector<fs::path> out;
  for (const fs::path& p : paths)
    out.push_back(final_ / p.lexically_relative(staging_));
  return out;
}

RunOutcome run_and_write(const RunSpec& spec, std::span<const VoxelKey> observable) {
  return run_and_write(spec,
                       [&] { return std::vector<VoxelKey>(observable.begin(), observable.end()); });
}

RunOutcome run_and_write(const RunSpec& spec,
                         const std::function<std::vector<VoxelKey>()>& estimate,
                         std::size_t* observable_size) {
  StagedDirectory dir(spec.out, mission_output,
                      "a mission's output");  // refuses a bad --out before the mission
  MissionConfig c = spec.config;
  const double frames_expected = c.engine.planner.endurance_s * c.frame_rate_hz;
  c.keep_saliency_every =
      spec.saliency_frames > 0
          ? std::max(1, static_cast<int>(frames_expected / spec.saliency_frames))
          : 0;
  Mission mission(*spec.world, c);
  const double endurance = c.engine.planner.endurance_s;
  const MissionResult r = mission.run(
      [&](double t, double eps, PlanPhase phase) {
        if (spec.progress)
          std::fprintf(stderr, "\r  t %6.1f / %.0f s   explored %5.1f %%   %-15s", t, endurance,
                       100.0 * eps, to_string(phase));
      },
      spec.observer);
  if (spec.progress) std::fprintf(stderr, "\n");
  const std::vector<VoxelKey> observable = estimate();
  if (observable_size != nullptr) *observable_size = observable.size();
  RunOutcome out;
  out.metrics = compute_metrics(*spec.world, r, planner_camera(c.engine.camera), observable);
  const io::RunIdentity id{spec.scene_name, spec.scene_file, spec.planner, c.engine.planner.seed};
  out.json = io::metrics_to_json(id, r, out.metrics);

  std::vector<fs::path> written = io::write_mission_report(dir.staging(), id, c, r, out.metrics);
  io::save_map(*r.map, dir.staging() / "map.vsepmap");
  written.push_back(dir.staging() / "map.vsepmap");
  for (const fs::path& p : write_mission_pictures(dir.staging(), *spec.world, c, r))
    written.push_back(p);
  out.written = dir.publish(written);
  out.mission_wall_s = r.wall_time_s;
  return out;
}

}  // namespace vsep::cli
